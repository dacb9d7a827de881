// The fixed parts of the viewer page (inspect/view.h): its style sheet, the error hook that runs
// first (every script error and console.error into <pre id="errors">), and the player script
// that reads <script id="clip-data"> (docs/view.md). Constant text; thread-safe.
#pragma once

namespace mocapforge::inspect {

extern const char kViewPageStyle[];
extern const char kViewPageErrorHook[];
extern const char kViewPageScript[];

}  // namespace mocapforge::inspect
