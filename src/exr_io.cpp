// exr_io: placeholder until implemented.
#include "ao/core/error.h"
