// tspace normalmap: the PNG normal-map subcommands (cli/normalmap.cpp).
#pragma once

int run_normalmap(int argc, char** argv);
