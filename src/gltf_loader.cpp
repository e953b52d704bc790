// gltf_loader: placeholder until implemented.
#include "ao/core/error.h"
