// Moved: the per-clip files (canonical clips included) are pipeline/clip_files.h. This header
// only forwards to it until every includer names the new one.
#pragma once

#include "pipeline/clip_files.h"
