/* cli: rendering; placeholder until the render work lands (issue 5) */
#include "cli.h"

int cmd_render(int argc, char** argv)
{
    (void)argc, (void)argv;
    return cli_usage_error("'render' is not built yet");
}
int cmd_plot(int argc, char** argv)
{
    (void)argc, (void)argv;
    return cli_usage_error("'plot' is not built yet");
}
void cli_bench_render(FILE* out)
{
    (void)out;
}
