// Which kernels the loaded OpenBLAS runs. OpenBLAS picks them for the CPU when it loads (before
// main(); the core links it through Ceres), unless OPENBLAS_CORETYPE names them. The choice sets
// the learner's speed (on this project's Zen 5 machines the AVX-512 kernels OpenBLAS picks itself
// run its updates 1.5x faster than the "Haswell" ones their environment pins) and the last bits
// of its float sums, and so a run's numbers: runs record it (provenance) and --version prints it.
#pragma once

namespace dt {

// "Cooperlake", "SkylakeX", "Haswell", ...; "" when no OpenBLAS is loaded; "not OpenBLAS: sgemm_
// from <library>" when another BLAS comes first in the global scope (and so serves the learners).
const char* blas_kernels();

}  // namespace dt
