// The portable kernel table (x86-64 baseline; any CPU).
#include "v2m/dense/cost_volume.h"
#include "v2m/dense/kernels.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cstdlib>

namespace v2m::dense::internal {

namespace generic_scalar {
#include "v2m/dense/kernels_generic_inl.h"
}  // namespace generic_scalar

const Kernels& ScalarKernels() {
  using namespace generic_scalar;
  static const Kernels table{SimdLevel::kScalar,      GenericSadRow,        GenericCensusRow,
                             GenericAccumulate,       GenericBoxScaleRow,   GenericUpdateBoxScaleRow,
                             GenericCensusPlanes,     GenericScaleRow,      GenericFinishCostRow,
                             GenericSgmRow,           GenericWinnerRow,     GenericMedianRow,
                             GenericCostStatsRow};
  return table;
}

const Kernels& ActiveKernels() {
  return ActiveSimdLevel() == SimdLevel::kAvx2 ? Avx2Kernels() : ScalarKernels();
}

}  // namespace v2m::dense::internal
