/* cli: `molesim plot`: the paper's figures and the engines' convergence as PNG plots */
#include "cli.h"

int cmd_plot(int argc, char** argv)
{
    (void)argc, (void)argv;
    return cli_usage_error("'plot' is not built yet");
}
