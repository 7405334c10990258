/* fuzz_urdf.c - libFuzzer target: bytes -> urdfdom (urdf_io.cpp) -> dh_urdf_import in both
 * conventions.  besides ASan and UBSan it checks the contract of import: a refusal has a
 * message; a robot file it writes loads (dh_load_buffer) with the chain's joint count, and
 * urdf writes that robot back (a serial chain: never refused).
 * build and run: make fuzz (tests/fuzz/run.sh). */
#include "model.h"
#include "out.h"
#include "urdf_in.h"
#include "urdf_io.h"
#include "urdf_out.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(c) do { if (!(c)) __builtin_trap(); } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[200];
    dhu_urdf *u = dhu_urdf_parse((const char *)data, size, err, sizeof err);
    if (!u) { CHECK(err[0] != 0); return 0; }
    for (int conv = 0; conv < 2; conv++) {
        dh_out o;
        dh_out_init(&o, -1, DH_PLAIN);
        err[0] = 0;
        if (dh_urdf_import(u, "fuzz.urdf", NULL, conv, &o, err, sizeof err)) {
            CHECK(err[0] != 0);
            dh_out_free(&o);
            continue;
        }
        dh_diag d;
        dh_model *m = dh_load_buffer("import.dh", o.buf + o.done, o.len - o.done, &d);
        CHECK(m != NULL);
        CHECK(m->nchain == 1 && m->convention == conv);
        dh_out x;
        dh_out_init(&x, -1, DH_PLAIN);
        dh_urdf_report rep;
        int r = dh_urdf_write(m, 0, &x, &rep);
        CHECK(r == DH_URDF_OK);
        free(rep.dropped);
        dh_out_free(&x);
        dh_free(m);
        dh_out_free(&o);
    }
    dhu_urdf_free(u);
    return 0;
}
