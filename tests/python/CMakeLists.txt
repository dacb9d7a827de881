# The PyTorch consumers in examples/ (issues 8 and 19), run by Debian's python3 with
# python3-torch, python3-h5py and python3-numpy (run.sh installs them; without torch these tests
# fail, they do not skip). They read the demo dataset that the mocapforge_python_shards fixture
# of tests/pipeline/shards_tests.cmake builds in the build tree (the one test_read_shards.py
# reads), and the pfnn-layout copy of it that the fixture below builds.
set(mocapforge_python_demo_dir ${PROJECT_BINARY_DIR}/tests/pipeline/python_read_shards/out/demo)
set(mocapforge_python_env OMP_NUM_THREADS=1 PYTHONDONTWRITEBYTECODE=1)

# The demo with [features] layout = "pfnn": samples/ copied into the build tree, the layout
# line of the copy's demo.toml rewritten (the build fails if the line is not there).
set(mocapforge_python_pfnn_dir ${CMAKE_CURRENT_BINARY_DIR}/pfnn_demo)
add_test(NAME python_pfnn_shards_build
  COMMAND /bin/sh -c "rm -rf \"$0\" && mkdir -p \"$0\" && cp -R \"$1\" \"$0/samples\" && grep -q '^layout = \"mcst\"' \"$0/samples/demo.toml\" && sed -i 's/^layout = \"mcst\"/layout = \"pfnn\"/' \"$0/samples/demo.toml\" && \"$2\" build --quiet \"$0/samples/demo.toml\""
    ${mocapforge_python_pfnn_dir} ${PROJECT_SOURCE_DIR}/samples $<TARGET_FILE:mocapforge>)
set_tests_properties(python_pfnn_shards_build PROPERTIES FIXTURES_SETUP mocapforge_python_pfnn_shards)

# The Dataset: chunk blocks, seeded order, lazy per-worker h5py handles (forked and spawned
# workers), every row once per epoch and equal to h5py's direct reads; sequence windows.
add_test(NAME python_mcst_dataset
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_mcst_dataset.py ${mocapforge_python_demo_dir})
# The layout slicing and the PFNN phase function, against the layout JSON and known values.
add_test(NAME python_baselines_parts
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_baselines.py ${mocapforge_python_demo_dir})
# The models: a few steps each on CPU; each fails if its loss does not fall (last 5 vs first 5).
add_test(NAME python_train_mcst
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/train_mcst.py ${mocapforge_python_demo_dir}
    --steps 40 --workers 2 --threads 1)
add_test(NAME python_train_mlp_one_past
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/train_mlp.py ${mocapforge_python_demo_dir} --past 1 --steps 30)
add_test(NAME python_train_mlp_k_past
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/train_mlp.py ${mocapforge_python_demo_dir} --past 0 --steps 30)
add_test(NAME python_train_lstm
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/train_lstm.py ${mocapforge_python_demo_dir} --steps 30)
set_tests_properties(python_mcst_dataset python_baselines_parts python_train_mcst python_train_mlp_one_past
    python_train_mlp_k_past python_train_lstm PROPERTIES
  FIXTURES_REQUIRED mocapforge_python_shards
  ENVIRONMENT "${mocapforge_python_env}"
  PROCESSORS 2
  TIMEOUT 600)
add_test(NAME python_train_pfnn
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/train_pfnn.py ${mocapforge_python_pfnn_dir}/out/demo --steps 30)
set_tests_properties(python_train_pfnn PROPERTIES
  FIXTURES_REQUIRED mocapforge_python_pfnn_shards
  ENVIRONMENT "${mocapforge_python_env}"
  PROCESSORS 2
  TIMEOUT 600)
