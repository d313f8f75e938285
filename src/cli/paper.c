#include "cli.h"
int cli_paper_table(FILE* out, bool markdown) { (void)out; (void)markdown; return 0; }
