/* render tests: an OSMesa context that cannot be made at all is a skip (exit 77), anything
 * else a failure. True when the probe renderer failed for OSMesa, with its message printed. */
#ifndef MOLE_TEST_OSMESA_PROBE_H
#define MOLE_TEST_OSMESA_PROBE_H

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "molesim/render.h"

static inline bool osmesa_absent(void)
{
    MoleRendererDef def = mole_renderer_default();
    def.width = def.height = 16;
    MoleError err = {{0}};
    MoleRenderer* probe = mole_renderer_create(&def, &err);
    bool absent = !probe && strstr(err.msg, "OSMesa") != NULL;
    if (absent)
        printf("skipped: %s\n", err.msg);
    mole_renderer_destroy(probe);
    return absent;
}

#endif
