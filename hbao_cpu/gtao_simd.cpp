// Highway kernel of Gtao (hbao_kernels.h). Placeholder until the kernel lands.
#include "ao/core/error.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

void GtaoRowsSimd(const AoKernelArgs&, const GtaoParams&, int, int) { throw Error("gtao: the kernel is not built yet"); }

}  // namespace ao::hbao_detail
