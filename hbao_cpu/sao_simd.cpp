// Highway kernel of Sao (hbao_kernels.h). Placeholder until the kernel lands.
#include "ao/core/error.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

void SaoRowsSimd(const AoKernelArgs&, const SaoParams&, int, int) { throw Error("sao: the kernel is not built yet"); }

}  // namespace ao::hbao_detail
