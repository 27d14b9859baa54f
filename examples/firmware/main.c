/* main.c: attitude integration example for the generated rbm_so3 C code.
 *
 * A typical firmware loop: a gyro reports the body angular rate w, and the
 * attitude R is updated every dt with R <- R exp(w dt) (rbm_so3_plus_f).
 * Here w is constant, so the exact answer is known in closed form,
 * R = exp(w T) with T = N dt, and the two are compared with the geodesic
 * distance rbm_so3_dist_f.  Float API only; no heap.  (|w T| = 6.2 rad is
 * more than pi; exp and dist handle that, as dist uses the shortest angle.)
 *
 * Note: in float, the integrated R also drifts slowly off SO(3) (here its
 * rows end up about 1e-5 short of unit length).  The distance measures only
 * the rotation, not this drift; long-running firmware re-orthonormalises R
 * from time to time.
 *
 * Output goes through semihosting (printf); the return value becomes the
 * QEMU exit code: 0 if the integrated and closed-form attitudes agree.
 */
#include <stdio.h>
#include <string.h>
#include <stdint.h>

#include "rbm_so3.h"

#define N_STEPS 1000
#define DT 0.01f
#define TOL 1e-4f

/* Raw IEEE-754 bits of a float, for exact comparison across machines. */
static unsigned long float_bits(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long)u;
}

static void print_matrix(const char *name, const float R[9])
{
    int i;
    for (i = 0; i < 3; ++i) {
        printf("%s[%d] = %08lx %08lx %08lx  (% e % e % e)\n", name, i,
               float_bits(R[3 * i]), float_bits(R[3 * i + 1]), float_bits(R[3 * i + 2]),
               (double)R[3 * i], (double)R[3 * i + 1], (double)R[3 * i + 2]);
    }
}

int main(void)
{
    static const float w[3] = { 0.3f, -0.2f, 0.5f }; /* body rate, rad/s */
    static const float R0[9] = { 1.0f, 0.0f, 0.0f,
                                 0.0f, 1.0f, 0.0f,
                                 0.0f, 0.0f, 1.0f };
    float R[9];      /* integrated attitude */
    float R_ref[9];  /* closed form exp(w T) */
    float dw[3];     /* rotation in one step */
    float wT[3];     /* total rotation vector */
    float d;
    int k;

    memcpy(R, R0, sizeof R);
    for (k = 0; k < 3; ++k) {
        dw[k] = w[k] * DT;
        wT[k] = w[k] * (DT * (float)N_STEPS);
    }

    /* The update loop: outputs may alias inputs, so update R in place. */
    for (k = 0; k < N_STEPS; ++k) {
        rbm_so3_plus_f(R, dw, R);
    }

    rbm_so3_exp_f(wT, R_ref);
    d = rbm_so3_dist_f(R, R_ref);

    print_matrix("R", R);
    print_matrix("R_ref", R_ref);
    printf("dist = %08lx\n", float_bits(d));
    printf("dist = %e rad (tolerance %e)\n", (double)d, (double)TOL);

    if (d < TOL) {
        printf("PASS\n");
        return 0;
    }
    printf("FAIL\n");
    return 1;
}
