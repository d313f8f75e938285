#include "cli.h"
int cmd_bench(int argc, char** argv) { (void)argc; (void)argv; return 0; }
