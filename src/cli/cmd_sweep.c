/* cli: sweeps; placeholder until the sweep work lands (issue 3) */
#include "cli.h"

static int missing(const char* what)
{
    return cli_usage_error("'%s' is not built yet", what);
}
int cmd_sweep(int argc, char** argv)
{
    (void)argc, (void)argv;
    return missing("sweep");
}
int cmd_merge(int argc, char** argv)
{
    (void)argc, (void)argv;
    return missing("merge");
}
int cmd_reproduce(int argc, char** argv)
{
    (void)argc, (void)argv;
    return missing("reproduce");
}
void cli_bench_sweep(FILE* out)
{
    (void)out;
}
