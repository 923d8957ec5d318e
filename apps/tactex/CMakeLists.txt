add_executable(tactex_cli
  main.cc
  report_command.cc
  commands.cc
  experiment_command.cc
  paths.cc
)
set_target_properties(tactex_cli PROPERTIES OUTPUT_NAME tactex)
target_link_libraries(tactex_cli PRIVATE tactex::tactex tactex_warnings CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
