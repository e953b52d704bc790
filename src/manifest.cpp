// manifest: placeholder until implemented.
#include "ao/core/error.h"
