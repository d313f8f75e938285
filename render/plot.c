/* render: plots through PLplot (pngcairo) */
#include "render.h"
