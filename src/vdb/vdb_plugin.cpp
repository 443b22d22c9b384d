// The entry point of libmolten_vdb.so (vdb_plugin.h).
#include "vdb/vdb_plugin.h"

extern "C" __attribute__((visibility("default"))) const molten::VdbPluginApi* molten_vdb_plugin_api() {
  static const molten::VdbPluginApi api{molten::kVdbPluginVersion, &molten::vdb_plugin::meshParticleSurface,
                                        &molten::vdb_plugin::writeVdbPoints, &molten::vdb_plugin::readVdbPoints};
  return &api;
}
