// What a generated model package says about itself: <name>_model.hpp defines
// `inline constexpr sqhoi::ModelInfo kInfo` (sqhoi-codegen, docs/codegen.md):
// class names, the action -> (verb, noun) table and where the package came
// from, as constant data, so firmware names its predictions without reading
// any JSON. Freestanding.
#pragma once

#include <cstdint>

namespace sqhoi {

struct ModelInfo {
  const char* package = "";          // the package name (sqhoi-codegen --name)
  const char* target = "";           // codegen target, e.g. "portable"
  const char* codegen_version = "";  // sqhoi-codegen's version
  const char* config_name = "";      // config.json "name"
  uint64_t config_hash = 0;          // FNV-1a 64 of config.json's bytes
  uint64_t checkpoint_hash = 0;      // FNV-1a 64 of model.safetensors' bytes
  const char* calibration = "";      // the calibration source, without paths
  uint64_t calibration_hash = 0;     // FNV-1a 64 of its files' bytes in name order; 0 for synthetic:N
  int32_t actions = 0, verbs = 0, nouns = 0;
  const char* const* action_names = nullptr;  // [actions], "verb noun"
  const char* const* verb_names = nullptr;    // [verbs]
  const char* const* noun_names = nullptr;    // [nouns]
  const int32_t (*action_verb_noun)[2] = nullptr;  // [actions]: the action's verb, noun
};

// Class i's name, or "?" for an index outside the table (e.g. -1 before infer).
constexpr const char* ClassName(const char* const* names, int32_t count, int32_t i) {
  return names != nullptr && i >= 0 && i < count ? names[i] : "?";
}
constexpr const char* ActionName(const ModelInfo& m, int32_t a) { return ClassName(m.action_names, m.actions, a); }
constexpr const char* VerbName(const ModelInfo& m, int32_t v) { return ClassName(m.verb_names, m.verbs, v); }
constexpr const char* NounName(const ModelInfo& m, int32_t n) { return ClassName(m.noun_names, m.nouns, n); }
// The verb / noun an action is made of (-1 outside the table).
constexpr int32_t ActionVerb(const ModelInfo& m, int32_t a) {
  return m.action_verb_noun != nullptr && a >= 0 && a < m.actions ? m.action_verb_noun[a][0] : -1;
}
constexpr int32_t ActionNoun(const ModelInfo& m, int32_t a) {
  return m.action_verb_noun != nullptr && a >= 0 && a < m.actions ? m.action_verb_noun[a][1] : -1;
}

}  // namespace sqhoi
