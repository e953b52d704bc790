// Command-line options over the manifest: the one way an option of `aoval run`, `aoval hbao` or
// `aoval reference` replaces a setting. Each such option is registered with the manifest key it
// sets; once the command has its manifest (a file, a model, a builtin, or an empty one for an
// engine's G-buffer), ApplyTo writes every option given into it, and the settings come from the
// manifest alone, through settings.h, under the manifest's own rules (README, "AO definitions").
// Options that have no manifest key (a reference's --replicates, HBAO's --seed) are not overlays.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ao/core/manifest.h"

namespace ao::cli {

class ManifestOverlay {
 public:
  // Registers `name` (e.g. "--steps") on `sub`. When given, ApplyTo calls apply(manifest, value);
  // an ao::Error it throws becomes a usage error naming the option (ParseOption), and the keys it
  // writes are recorded in Manifest::setBy, so the manifest's own refusals name the option.
  // `keys` lists them ("hbao.steps"), for the help text and setBy.
  template <class T>
  CLI::Option* Add(CLI::App* sub, const std::string& name, std::vector<std::string> keys, const std::string& help,
                   std::function<void(Manifest&, const T&)> apply) {
    auto value = std::make_shared<T>();
    CLI::Option* option = sub->add_option(name, *value, help);
    entries_.push_back({option, name, std::move(keys), [value, apply](Manifest& m) { apply(m, *value); }});
    return option;
  }
  // A text option kept as given: `check` (the setting's parser, e.g. Falloff::Parse) must accept
  // it, then it is stored in the manifest field `field(m)` returns (key `key`).
  template <class Check, class Field>
  CLI::Option* AddChecked(CLI::App* sub, const std::string& name, const std::string& key, const std::string& help,
                          Check check, Field field) {
    return Add<std::string>(sub, name, {key}, help, [check, field](Manifest& m, const std::string& v) {
      check(v);
      field(m) = v;
    });
  }
  // Every option given, in the order registered.
  void ApplyTo(Manifest& m) const;
  // Applies the options to a scratch manifest: a malformed value is a usage error (exit 2) before
  // the command reads any input.
  void Check() const;
  // Whether option `name` was given.
  bool Given(const std::string& name) const;

 private:
  struct Entry {
    CLI::Option* option;
    std::string name;
    std::vector<std::string> keys;
    std::function<void(Manifest&)> apply;
  };
  std::vector<Entry> entries_;
};

// The options `aoval run` and `aoval reference` share, one definition each: --resolution (the
// manifest's resolution), --radius (ao.radius and every method section's radius, as one radius for
// both sides), --spp, --stderr-target, --time-budget, --seed (reference.*).
void AddSceneOverlays(ManifestOverlay& overlay, CLI::App* sub);
// --radius alone (`aoval hbao`, whose --resolution is full | half): the same keys.
void AddRadiusOverlay(ManifestOverlay& overlay, CLI::App* sub, const std::string& help);
void AddReferenceOverlays(ManifestOverlay& overlay, CLI::App* sub);

// The pipeline keys every screen-space method's section shares (HbaoSpec, MethodSpec::common):
// an option of `aoval hbao` sets them for whichever method runs. Returns the sections.
std::vector<HbaoSpec*> MethodSections(Manifest& m);

}  // namespace ao::cli
