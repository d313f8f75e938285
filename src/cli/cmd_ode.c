/* cli: ODE-engine hooks; placeholder until the ODE engine lands (issue 4) */
#include "cli.h"

void cli_compare_convergence(FILE* out, const MoleParams* p, const MoleStroke* exact, bool json)
{
    (void)out, (void)p, (void)exact, (void)json;
}

void cli_bench_ode(FILE* out)
{
    (void)out;
}
