// The LibTorch plugin: everything that needs LibTorch (the learned
// predictor's network, training and fine-tuning, TorchScript, the VQ-VAE and
// CVAE planners) lives in one shared library, libhindsight_torch.so
// (src/learned/torch/), which the rest of hindsight loads with dlopen only when
// a command or spec needs it. Nothing else links LibTorch, so `hindsight
// --help`, `score`, `mine`, `render` ... never map it.
//
// The interface is a table of plain function pointers per module (e.g.
// learned/predictor/backend.h), returned by one `extern "C"` entry point of the plugin
// each. Those tables pass C++ types (std::string, std::function, the
// modules' structs), so the plugin must come from the same build as the
// program that loads it: on load, the plugin's ABI string
// (TorchPluginAbi()) must equal the loader's, or loading fails with a line
// that says so.
#pragma once
#include <string>

namespace hindsight {

/// The file name of the plugin.
inline constexpr const char* kTorchPluginFile = "libhindsight_torch.so";

/// The environment variable that names the plugin file to load (overrides
/// the search).
inline constexpr const char* kTorchPluginEnv = "HINDSIGHT_TORCH_PLUGIN";

/// "hindsight.torch-plugin/1 <version> <compiler> <sanitizers>": what a plugin
/// and the program loading it must agree on. Bump the leading number when a
/// backend table changes shape.
std::string TorchPluginAbi();

/// The entry point `symbol` of the plugin (loaded on first use, thread-safe,
/// never unloaded). The plugin is looked for, in order: the file named by
/// $HINDSIGHT_TORCH_PLUGIN; libhindsight_torch.so next to the running
/// executable; in ../lib/hindsight/ from it; where this build put it (so
/// that test programs anywhere in the build tree find it). Throws
/// Unavailable, in one line, when the build has no plugin
/// (-DHINDSIGHT_WITH_TORCH=OFF), when none is found (naming the places
/// looked), when it does not load (dlerror), when its ABI differs, or when
/// it lacks `symbol`. `feature` names what needed it, for the message (e.g.
/// "train-predictor", "the learned: predictor").
void* TorchPluginEntry(const char* symbol, const std::string& feature);

/// The table of `Table` the plugin's entry point `entry` (`extern "C" const
/// Table* entry()`) returns, looked up once. Throws Unavailable as
/// TorchPluginEntry does.
template <typename Table>
const Table& TorchPluginTable(const char* entry, const std::string& feature) {
  using Entry = const Table* (*)();
  static const Table* const table = reinterpret_cast<Entry>(TorchPluginEntry(entry, feature))();
  return *table;
}

}  // namespace hindsight
