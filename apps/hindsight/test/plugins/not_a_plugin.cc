// A shared library that is not a hindsight plugin, for plugin_cli_test.cc.
extern "C" __attribute__((visibility("default"))) int not_a_hindsight_plugin() { return 1; }
