// Scalar twin of the Gtao kernel (hbao_kernels.h). Placeholder until the kernel lands.
#include "ao/core/error.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

void GtaoRowsScalar(const AoKernelArgs&, const GtaoParams&, int, int) { throw Error("gtao: the kernel is not built yet"); }

}  // namespace ao::hbao_detail
