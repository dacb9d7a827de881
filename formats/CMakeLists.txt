# formats: readers and writers for files (BVH, config, HDF5). Knows nothing of features.
add_library(mocapforge_formats STATIC
  heightmap.cc obj_mesh.cc
  status.cc
  config.cc
  config_check.cc
  config_write.cc
  profile_file.cc
  toml_text.cc
  bvh_reader.cc
  bvh_writer.cc
  file_io.cc
  h5_file.cc
  annotations.cc
  sha256.cc
)
target_link_libraries(mocapforge_formats
  PUBLIC mocapforge_options nlohmann_json::nlohmann_json
  PRIVATE HDF5::HDF5 ${HDF5_CXX_LIBRARIES})
target_include_directories(mocapforge_formats SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
# h5_file.cc deflates shard chunks itself (parallel compression, H5Dwrite_chunk).
find_package(ZLIB REQUIRED)
target_link_libraries(mocapforge_formats PRIVATE ZLIB::ZLIB)
# sha256.cc hashes with libcrypto (Debian libssl-dev; sha256.h says why).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(mocapforge_formats PRIVATE OpenSSL::Crypto)
# toml++ stays inside the TOML readers (config.cc, profile_file.cc).
target_link_libraries(mocapforge_formats PRIVATE tomlplusplus::tomlplusplus)
