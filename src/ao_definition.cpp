// AO definitions and presets (DESIGN.md §1).
#include "ao/core/ao_definition.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "ao/core/constants.h"
#include "ao/core/error.h"

namespace ao {

namespace {}

double Falloff::Eval(double s) const {
  switch (kind) {
    case Kind::kNone:
      return 1.0;
    case Kind::kQuadratic:
      return 1.0 - s * s;
    case Kind::kLinear:
      return 1.0 - s;
    case Kind::kPower:
      return 1.0 - std::pow(s, power);
  }
  return 1.0;
}

std::string Falloff::Name() const {
  switch (kind) {
    case Kind::kNone:
      return "none";
    case Kind::kQuadratic:
      return "quadratic";
    case Kind::kLinear:
      return "linear";
    case Kind::kPower:
      return fmt::format("power:{}", power);
  }
  return "none";
}

Falloff Falloff::Parse(const std::string& text) {
  Falloff f;
  if (text == "none") return f;
  if (text == "quadratic") {
    f.kind = Kind::kQuadratic;
    return f;
  }
  if (text == "linear") {
    f.kind = Kind::kLinear;
    return f;
  }
  if (text.rfind("power:", 0) == 0) {
    const std::string num = text.substr(6);
    char* end = nullptr;
    const double p = std::strtod(num.c_str(), &end);
    if (num.empty() || end != num.c_str() + num.size() || !(p > 0.0) || !std::isfinite(p))
      throw Error(fmt::format("falloff '{}': the exponent must be a positive finite number", text));
    f.kind = Kind::kPower;
    f.power = p;
    return f;
  }
  throw Error(fmt::format("falloff '{}' is not one of none, quadratic, linear, power:p", text));
}

Weighting ParseWeighting(const std::string& text) {
  if (text == "uniform") return Weighting::kUniform;
  if (text == "cosine") return Weighting::kCosine;
  throw Error(fmt::format("weighting '{}' is not one of uniform, cosine", text));
}

NormalSource ParseNormalSource(const std::string& text) {
  if (text == "geometric") return NormalSource::kGeometric;
  if (text == "shading") return NormalSource::kShading;
  throw Error(fmt::format("normal source '{}' is not one of geometric, shading", text));
}

const char* Name(Weighting w) { return w == Weighting::kUniform ? "uniform" : "cosine"; }
const char* Name(NormalSource n) { return n == NormalSource::kGeometric ? "geometric" : "shading"; }

std::string AoDefinition::Describe() const {
  return fmt::format("{} weighting, radius {}, falloff {}, angle bias {:.3f} deg, {} normals, cone {:.3f} deg",
                     Name(weighting), radiusWorld, falloff.Name(), angleBiasRad * 180.0 / kPi, Name(normals),
                     coneHalfAngleRad * 180.0 / kPi);
}

void AoDefinition::Validate() const {
  if (!(radiusWorld > 0.0)) throw Error(fmt::format("AO radius {} must be positive (or inf)", radiusWorld));
  if (!(angleBiasRad >= 0.0 && angleBiasRad < 0.5 * kPi))
    throw Error(fmt::format("angle bias {} deg must be in [0, 90)", angleBiasRad * 180.0 / kPi));
  if (!(coneHalfAngleRad > 0.0 && coneHalfAngleRad <= 0.5 * kPi))
    throw Error(fmt::format("cone half-angle {} deg must be in (0, 90]", coneHalfAngleRad * 180.0 / kPi));
  if (falloff.kind == Falloff::Kind::kPower && !(falloff.power > 0.0 && std::isfinite(falloff.power)))
    throw Error("falloff exponent must be positive and finite");
}

AoDefinition PresetHbao(double radiusWorld, double angleBiasRad) {
  AoDefinition d;
  d.weighting = Weighting::kUniform;
  d.radiusWorld = radiusWorld;
  d.falloff.kind = Falloff::Kind::kQuadratic;
  d.angleBiasRad = angleBiasRad;
  return d;
}

AoDefinition PresetCosine(double radiusWorld) {
  AoDefinition d;
  d.weighting = Weighting::kCosine;
  d.radiusWorld = radiusWorld;
  return d;
}

AoDefinition PresetMentalRay(double radiusWorld, double spread, double falloffExponent) {
  if (!(spread > 0.0 && spread <= 1.0)) throw Error(fmt::format("mentalray spread {} must be in (0, 1]", spread));
  AoDefinition d;
  d.weighting = Weighting::kCosine;
  d.radiusWorld = radiusWorld;
  d.coneHalfAngleRad = spread * 0.5 * kPi;
  d.falloff.kind = Falloff::Kind::kPower;
  d.falloff.power = falloffExponent;
  d.Validate();
  return d;
}

}  // namespace ao
