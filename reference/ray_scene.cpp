// Embree scene wrapper: placeholder until implemented.
#include "ao/core/error.h"
