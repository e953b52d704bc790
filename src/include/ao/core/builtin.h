// Procedural scenes addressable as builtin:NAME?key=value&key=value. Each has a default camera,
// resolution and AO radius, and most are closed-form cases of DESIGN.md §5.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/scene.h"

namespace ao {

struct BuiltinParam {
  std::string name;
  double defaultValue;
  std::string help;  // unit and meaning
};

struct BuiltinInfo {
  std::string name;
  std::string summary;
  std::vector<BuiltinParam> params;
};

struct BuiltinScene {
  Scene scene;
  Camera camera;                         // default camera at the default resolution
  double radiusWorld = 1.0;              // default AO radius
  std::map<std::string, double> params;  // resolved parameter values
};

// Every built-in, in listing order.
const std::vector<BuiltinInfo>& Builtins();

// Builds NAME with the given parameters (others at their defaults). Throws ao::Error for an
// unknown name, an unknown parameter or an out-of-range value.
BuiltinScene MakeBuiltin(const std::string& name, const std::map<std::string, double>& params);

// Parses "builtin:NAME?k=v&k=v" (the "builtin:" prefix required) and builds it.
BuiltinScene MakeBuiltinFromSpec(const std::string& spec);

}  // namespace ao
