// The AO quantity, defined exactly as DESIGN.md §1: weighting, local radius, falloff, angle bias,
// normal source. Output is accessibility A = 1 - O in [0,1], 1 = open.
#pragma once

#include <limits>
#include <string>

namespace ao {

enum class Weighting {
  kUniform,  // O = (1/2pi) Int W [t<=R] dw: the solid-angle fraction HBAO integrates
  kCosine,   // O = (1/pi) Int W [t<=R] cos(theta) dw: GTAO, pbrt-v4, Landis 2002
};

struct Falloff {
  enum class Kind { kNone, kQuadratic, kLinear, kPower };
  Kind kind = Kind::kNone;
  double power = 1.0;  // only for kPower: W = 1 - s^p, p > 0

  // W(s) for s = t/R in [0,1]. kNone: 1; kQuadratic: 1-s^2 (NVIDIA's HBAO shader);
  // kLinear: 1-s; kPower: 1-s^p (Mental Ray's falloff exponent).
  double Eval(double s) const;
  std::string Name() const;                       // "none", "quadratic", "linear", "power:p"
  static Falloff Parse(const std::string& text);  // throws ao::Error on anything else
};

enum class NormalSource { kGeometric, kShading };

struct AoDefinition {
  Weighting weighting = Weighting::kUniform;
  double radiusWorld = std::numeric_limits<double>::infinity();  // R > 0, world units; may be +inf
  Falloff falloff;                                               // default none; ignored when R is infinite (s = 0)
  double angleBiasRad = 0.0;                                     // beta in [0, pi/2): directions below it count as open
  NormalSource normals = NormalSource::kGeometric;
  double coneHalfAngleRad = 1.5707963267948966;  // Mental Ray `spread`: pi/2 is the hemisphere

  std::string Describe() const;  // one line for logs and JSON
  void Validate() const;         // throws ao::Error on out-of-range values
};

// Named presets (DESIGN.md §1).
// hbao: uniform + quadratic falloff + the HBAO run's angle bias.
AoDefinition PresetHbao(double radiusWorld, double angleBiasRad);
// cosine: cosine weighting, no falloff, no bias.
AoDefinition PresetCosine(double radiusWorld);
// mentalray: mib_amb_occlusion with `spread` in (0,1] (cone half-angle spread*pi/2, cosine
// weighted within the cone) and falloff exponent p (W = 1 - s^p).
AoDefinition PresetMentalRay(double radiusWorld, double spread, double falloffExponent);
// mib_amb_occlusion's defaults: spread 0.8; falloff exponent 1 (its linear falloff).
constexpr double kMentalRayDefaultSpread = 0.8;
constexpr double kMentalRayDefaultFalloffExponent = 1.0;

Weighting ParseWeighting(const std::string& text);        // "uniform" | "cosine"
NormalSource ParseNormalSource(const std::string& text);  // "geometric" | "shading"
const char* Name(Weighting w);
const char* Name(NormalSource n);

}  // namespace ao
