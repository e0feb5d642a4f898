// A plugin from "another build" for plugin_cli_test.cc: the entry points of a
// LibTorch plugin with an ABI string no build of this version has.
extern "C" __attribute__((visibility("default"))) const char* hindsight_torch_plugin_abi() {
  return "hindsight.torch-plugin/0 another build";
}
