/* The model interface of the C reference integrator (mirrors walkerlab.hybrid.kernels).
 *
 * A model is a set of plain C functions with fixed signatures, reached through function
 * pointers (as walkerlab's numba integrator reaches its kernels as first-class function
 * values). States and parameters are double arrays, the discrete state an int64 array.
 * An event function that cannot occur in the current discrete state is NaN.
 */
#ifndef WL_MODEL_H
#define WL_MODEL_H

#include <stdint.h>

typedef void (*wl_field_fn)(const double *x, const int64_t *s, const double *p, double *out);
typedef void (*wl_reset_fn)(int64_t i, const double *x, const int64_t *s, const double *p,
                            double *x_out, int64_t *s_out);
typedef void (*wl_grad_fn)(int64_t i, const double *x, const int64_t *s, const double *p,
                           double *out);

typedef struct {
    int n;                   /* continuous states */
    int m;                   /* event functions */
    int nsd;                 /* discrete states */
    wl_field_fn rhs;         /* f(x, s, p) */
    wl_field_fn events;      /* every event function h(x, s, p), length m */
    wl_reset_fn reset;       /* jump of event i: must copy what it does not change */
    wl_grad_fn event_grad;   /* dh_i/dx, or NULL: central differences (as walkerlab) */
} wl_model;

/* the model linked into the shared library next to the integrator */
extern const wl_model wl_the_model;

#endif
