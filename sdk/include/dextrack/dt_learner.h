/* Learner plugin kind: a policy with a value function that acts on batches of observations and
 * improves from rollout batches (reinforcement learning, optionally with action supervision from
 * expert demonstrations). The host owns the environment, the rollout buffers and the files; the
 * learner owns its networks, optimiser, normalisers and random generator.
 *
 * Threading: one learner is used from one thread at a time. The learner may use threads inside a
 * call (its `threads` option). last_error returns the message of the last failed call on the
 * calling thread.
 */
#ifndef DEXTRACK_DT_LEARNER_H
#define DEXTRACK_DT_LEARNER_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dt_learner dt_learner; /* opaque, owned by the plugin */

/* The processes that learn as one (ABI 1.7): data-parallel training over MPI ranks, without the
 * plugin linking MPI. The host owns it and keeps it alive for as long as the learner. */
#define DT_COLLECTIVE_VERSION 1u
typedef struct dt_collective {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t rank;  /* this process, 0 .. ranks - 1 */
  uint32_t ranks; /* at least 2 (alone, the host passes no collective) */
  void* context;
  /* Replaces values[0 .. count) by their element-wise sums over the ranks. Every rank makes the
   * same calls, with the same counts, in the same order. Returns as dt_write_fn does: a dt_status
   * (DT_OK on success) from ABI 1.9, nonzero on success before. */
  int32_t (*sum)(void* context, double* values, uint64_t count);
} dt_collective;

#define DT_LEARNER_SPEC_VERSION 2u /* 2: collective (ABI 1.7) */
typedef struct dt_learner_spec {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t observation_dim;
  uint32_t action_dim;
  uint64_t seed; /* the same seed, options and calls give the same results */
  uint32_t option_count;
  uint32_t reserved;
  const dt_option* options;
  /* Version 2. Null: the learner is alone. Otherwise (capability DT_LEARNER_CAP_COLLECTIVE) the
   * ranks act and learn as one learner over the rank-major concatenation of their worlds: every
   * rank holds `envs` worlds of each batch, and world n of rank r is world r * envs + n. */
  const dt_collective* collective;
} dt_learner_spec;

/* A rollout of `steps` control steps in `envs` environments; row r = t * envs + n. Actions are
 * the ones act() sampled (before the host clamps them); log_probs and values are act()'s. */
#define DT_LEARNER_BATCH_VERSION 1u
typedef struct dt_learner_batch {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t steps;
  uint32_t envs;
  const double* observations;   /* rows x observation_dim */
  const double* actions;        /* rows x action_dim */
  const double* log_probs;      /* rows */
  const double* values;         /* rows */
  const double* rewards;        /* rows */
  const uint8_t* dones;         /* rows: 1 when the episode ended with this step */
  const double* last_values;    /* envs: value of the observation after the last step */
  const double* expert_actions; /* rows x action_dim, or null: no supervision in this batch */
  const double* expert_mask;    /* rows, weights in [0, 1] (0 = no label), or null */
} dt_learner_batch;

/* What one update did, averaged over its minibatches. */
#define DT_LEARNER_STATS_VERSION 1u
typedef struct dt_learner_stats {
  uint32_t struct_size;
  uint32_t struct_version;
  double policy_loss;
  double value_loss;
  double imitation_loss; /* 0 without expert actions */
  double entropy;
  double kl;            /* mean KL(old || new) of the last epoch */
  double learning_rate; /* after this update's adaptation */
  double clip_fraction;
  double sigma; /* mean action standard deviation */
} dt_learner_stats;

/* Capability (ABI 1.5): the deterministic policy leaves dextrack as a standard file. */
#define DT_LEARNER_CAP_EXPORT (1ull << 0)
/* Capability (ABI 1.7): honours spec.collective. With a collective, a sampling act() with the same
 * count on every rank acts as one act() over the ranks' rows (the exploration noise is the
 * group's), and update() is collective: every rank calls it with its own rows (the same steps and
 * envs on every rank) and all apply the update one learner would make from the whole batch, within
 * floating-point reordering. Deterministic act(), save and load stay local. */
#define DT_LEARNER_CAP_COLLECTIVE (1ull << 1)

#define DT_LEARNER_VTABLE_VERSION 2u /* 2: export_policy (ABI 1.5) */
typedef struct dt_learner_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. A fresh learner; the spec and its options are only read during the call. */
  dt_status (*create)(const dt_learner_spec* spec, dt_learner** out);
  /* REQUIRED. */
  void (*destroy)(dt_learner* learner);
  /* REQUIRED. For `count` observations (count x observation_dim): actions (sampled, or the mean
   * when deterministic is nonzero), and optionally (null = not wanted) the means, the actions'
   * log-probabilities and the values (in reward units). */
  dt_status (*act)(dt_learner* learner, const double* observations, uint32_t count, int32_t deterministic,
                   double* actions, double* means, double* log_probs, double* values);
  /* REQUIRED. One learning update from a rollout; stats may be null. */
  dt_status (*update)(dt_learner* learner, const dt_learner_batch* batch, dt_learner_stats* stats);
  /* REQUIRED. The complete learner state (networks, optimiser, normalisers, generator). */
  dt_status (*save)(dt_learner* learner, dt_write_fn write, void* context);
  /* REQUIRED. Replaces the state with a saved one of a learner made with the same spec; refuses
   * (DT_ERROR_INVALID_ARGUMENT, saying why) bytes that are not such a state. */
  dt_status (*load)(dt_learner* learner, const void* data, uint64_t size);
  /* OPTIONAL (DT_LEARNER_CAP_EXPORT), vtable version 2. The deterministic policy as a file of
   * `format` ("torchscript": a TorchScript module whose forward takes a (count, observation_dim)
   * tensor of raw observations and returns the (count, action_dim) actions the host acts with,
   * clamped to [-1, 1], the observation normalisation included). DT_ERROR_UNSUPPORTED, naming
   * the formats it has, for another format. */
  dt_status (*export_policy)(dt_learner* learner, const char* format, dt_write_fn write, void* context);
} dt_learner_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_LEARNER_H */
