# From replica results to the numbers a user sees: estimates with errors, the steady-state
# verdict, distribution fits, theory for a scene.
roughgas_module(analysis roughgas_ensemble roughgas_fitting roughgas_theory roughgas_format
                nlohmann_json::nlohmann_json)
target_compile_definitions(roughgas_analysis PUBLIC ROUGHGAS_VERSION="${ROUGHGAS_VERSION_STRING}")
