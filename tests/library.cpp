// The one translation unit of the test executables that compiles tspace's entry points: they build with
// TSPACE_SEPARATE_COMPILATION (config.hpp), so each test file only declares them, instead of compiling every
// method's passes again (that took most of each file's 30-60 s of compiling). This is also the mode's test:
// the suites would not link if a declaration and its definition parted.
#define TSPACE_IMPLEMENTATION
#include <tspace/tspace.hpp>
