/* Generator plugin kind: a generative model over fixed-size task representations (DexTrack's
 * homotopy generator: a diffusion model that, given a task, proposes tasks that are good parents
 * for it). Trained unconditionally on examples, then, with conditions, fine-tuned into a
 * conditional model; sampling with a condition proposes examples for it, without one draws from
 * the unconditional model. The host builds the representations and maps proposals to real tasks.
 *
 * Arrays are row-major doubles: examples count x dim, conditions count x condition_dim.
 * Threading: one generator is used from one thread at a time.
 */
#ifndef DEXTRACK_DT_GENERATOR_H
#define DEXTRACK_DT_GENERATOR_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dt_generator dt_generator; /* opaque, owned by the plugin */

#define DT_GENERATOR_SPEC_VERSION 1u
typedef struct dt_generator_spec {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t dim;           /* size of one example */
  uint32_t condition_dim; /* size of one condition (0: unconditional only) */
  uint64_t seed;
  uint32_t option_count;
  uint32_t reserved;
  const dt_option* options;
} dt_generator_spec;

#define DT_GENERATOR_VTABLE_VERSION 1u
typedef struct dt_generator_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. */
  dt_status (*create)(const dt_generator_spec* spec, dt_generator** out);
  /* REQUIRED. */
  void (*destroy)(dt_generator* generator);
  /* REQUIRED. `steps` optimisation steps on the examples; conditions null = unconditional
   * training. loss (may be null): the mean training loss of the last steps. */
  dt_status (*train)(dt_generator* generator, const double* examples, const double* conditions, uint32_t count,
                     uint32_t steps, double* loss);
  /* REQUIRED. `count` samples; conditions (count x condition_dim) or null for unconditional ones. */
  dt_status (*sample)(dt_generator* generator, const double* conditions, uint32_t count, double* out);
  /* REQUIRED. The complete state. */
  dt_status (*save)(dt_generator* generator, dt_write_fn write, void* context);
  /* REQUIRED. Refuses (DT_ERROR_INVALID_ARGUMENT, saying why) bytes that are not such a state. */
  dt_status (*load)(dt_generator* generator, const void* data, uint64_t size);
} dt_generator_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_GENERATOR_H */
