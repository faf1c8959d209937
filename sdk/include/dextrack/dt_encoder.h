/* Encoder plugin kind: learns a fixed-size geometry feature of an object from point clouds
 * sampled on its surface (DexTrack's PointNet autoencoder), so that one controller can tell
 * objects apart. The host samples the clouds, caches the features and puts them in the
 * observation; the encoder owns its networks and optimiser.
 *
 * A cloud is `points` x 3 doubles (object frame, metres); a batch is count clouds, row-major.
 * Threading: one encoder is used from one thread at a time.
 */
#ifndef DEXTRACK_DT_ENCODER_H
#define DEXTRACK_DT_ENCODER_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dt_encoder dt_encoder; /* opaque, owned by the plugin */

#define DT_ENCODER_SPEC_VERSION 1u
typedef struct dt_encoder_spec {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t points;     /* points per cloud */
  uint32_t latent_dim; /* feature size */
  uint64_t seed;
  uint32_t option_count;
  uint32_t reserved;
  const dt_option* options;
} dt_encoder_spec;

#define DT_ENCODER_VTABLE_VERSION 1u
typedef struct dt_encoder_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. */
  dt_status (*create)(const dt_encoder_spec* spec, dt_encoder** out);
  /* REQUIRED. */
  void (*destroy)(dt_encoder* encoder);
  /* REQUIRED. `steps` optimisation steps on the batch; loss (may be null): the mean
   * reconstruction loss (Chamfer distance, m^2) after the last step. */
  dt_status (*train)(dt_encoder* encoder, const double* clouds, uint32_t count, uint32_t steps, double* loss);
  /* REQUIRED. count x latent_dim features. */
  dt_status (*encode)(dt_encoder* encoder, const double* clouds, uint32_t count, double* latents);
  /* REQUIRED. The decoder's reconstruction of each cloud: count x points x 3. */
  dt_status (*reconstruct)(dt_encoder* encoder, const double* clouds, uint32_t count, double* out);
  /* REQUIRED. The complete state (networks, optimiser). */
  dt_status (*save)(dt_encoder* encoder, dt_write_fn write, void* context);
  /* REQUIRED. Refuses (DT_ERROR_INVALID_ARGUMENT, saying why) bytes that are not such a state. */
  dt_status (*load)(dt_encoder* encoder, const void* data, uint64_t size);
} dt_encoder_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_ENCODER_H */
