#include "core/plugin.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"

#ifndef HINDSIGHT_VERSION
#error "HINDSIGHT_VERSION must be defined by the build"
#endif

namespace hindsight {
namespace {

// What a search found: the handle, or why there is none.
struct Loaded {
  void* handle = nullptr;
  std::string path;
  std::string error;  // one line, when handle is null
};

std::string ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

// The places looked, in order (see TorchPluginEntry).
std::vector<std::string> Candidates() {
  std::vector<std::string> out;
  if (const std::string dir = ExecutableDir(); !dir.empty()) {
    out.push_back(dir + "/" + kTorchPluginFile);
    out.push_back(dir + "/../lib/hindsight/" + kTorchPluginFile);
  }
#ifdef HINDSIGHT_TORCH_PLUGIN_BUILD_PATH
  out.push_back(HINDSIGHT_TORCH_PLUGIN_BUILD_PATH);
#endif
  return out;
}

// Opens `path` and checks its ABI; on failure, handle is null and error says why.
Loaded Open(const std::string& path) {
  Loaded l;
  l.path = path;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = dlerror();
    l.error = fmt::format("{} does not load: {}", path, e != nullptr ? e : "unknown error");
    return l;
  }
  using AbiFn = const char* (*)();
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "hindsight_torch_plugin_abi"));
  if (abi == nullptr) {
    l.error = fmt::format("{} is not a hindsight plugin (no hindsight_torch_plugin_abi)", path);
    dlclose(handle);
    return l;
  }
  if (const std::string theirs = abi(), ours = TorchPluginAbi(); theirs != ours) {
    l.error = fmt::format("{} is from another build (ABI \"{}\", this program needs \"{}\")", path,
                          theirs, ours);
    dlclose(handle);
    return l;
  }
  l.handle = handle;
  return l;
}

Loaded Search() {
#ifndef HINDSIGHT_WITH_TORCH
  Loaded none;
  none.error =
      "this build of hindsight has no LibTorch plugin (configured with "
      "-DHINDSIGHT_WITH_TORCH=OFF)";
  return none;
#else
  if (const char* env = std::getenv(kTorchPluginEnv); env != nullptr && *env != '\0') {
    Loaded l = Open(env);
    if (l.handle == nullptr) l.error = fmt::format("{} (from ${})", l.error, kTorchPluginEnv);
    return l;
  }
  std::string looked;
  for (const std::string& path : Candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      looked += (looked.empty() ? "" : ", ") + path;
      continue;
    }
    return Open(path);  // found: its own error, if any, is the one to report
  }
  Loaded none;
  none.error =
      fmt::format("the LibTorch plugin {} was not found (looked in: {}; set ${} to its path)",
                  kTorchPluginFile, looked, kTorchPluginEnv);
  return none;
#endif
}

const Loaded& Plugin() {
  static const Loaded loaded = Search();
  return loaded;
}

}  // namespace

std::string TorchPluginAbi() {
#ifdef HINDSIGHT_SANITIZE_BUILD
  const char* sanitizers = "asan+ubsan";
#else
  const char* sanitizers = "no-sanitizers";
#endif
  return fmt::format("hindsight.torch-plugin/1 {} gcc-{} {}", HINDSIGHT_VERSION, __VERSION__,
                     sanitizers);
}

void* TorchPluginEntry(const char* symbol, const std::string& feature) {
  const Loaded& p = Plugin();
  if (p.handle == nullptr)
    throw Unavailable(fmt::format("{} needs LibTorch: {}", feature, p.error));
  void* entry = dlsym(p.handle, symbol);
  if (entry == nullptr)
    throw Unavailable(
        fmt::format("{} needs LibTorch: {} has no entry point {}", feature, p.path, symbol));
  return entry;
}

}  // namespace hindsight
