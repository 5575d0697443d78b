// tspace normalmap: the PNG normal-map subcommands (cli/normalmap.cpp).
#pragma once

#include <string>

// `tspace normalmap SUB ...` (argv[1] is "normalmap"): the exit code. A failure's one line goes to stderr as
// "tspace: MESSAGE", or, where `error` is given (the fuzz target), into *error as MESSAGE.
int run_normalmap(int argc, char** argv, std::string* error = nullptr);
