# The input model: the Scene type, the key table, parse and override, TOML/JSON writers.
roughgas_module(scene roughgas_engine tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz.cmake)
