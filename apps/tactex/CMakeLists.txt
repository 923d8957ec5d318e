add_executable(tactex_cli
  main.cc
  report_command.cc
  report_views.cc
  commands.cc
  experiment_command.cc
  synthesize_command.cc
  paths.cc
  view_command.cc
)
set_target_properties(tactex_cli PROPERTIES OUTPUT_NAME tactex)
target_link_libraries(tactex_cli PRIVATE tactex::tactex tactex_warnings CLI11::CLI11
                                         nlohmann_json::nlohmann_json)

# `tactex view` embeds three.js (Debian's libjs-three, scripts/install-deps.sh) and the
# viewer's own page and scripts in the binary: the pages it writes inline them all.
find_file(TACTEX_THREE_JS three.min.js PATHS /usr/share/javascript/three/build NO_DEFAULT_PATH)
find_file(TACTEX_THREE_ORBIT_CONTROLS_JS OrbitControls.js
          PATHS /usr/share/javascript/three/examples/js/controls NO_DEFAULT_PATH)
if(NOT TACTEX_THREE_JS OR NOT TACTEX_THREE_ORBIT_CONTROLS_JS)
  message(FATAL_ERROR "three.js not found in /usr/share/javascript/three: install Debian's "
                      "libjs-three (bash scripts/install-deps.sh)")
endif()
set(viewer_dir ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(viewer_assets
  kViewerHtml=${viewer_dir}/viewer.html
  kViewerCss=${viewer_dir}/viewer.css
  kViewerJs=${viewer_dir}/viewer.js
  kThreeJs=${TACTEX_THREE_JS}
  kOrbitControlsJs=${TACTEX_THREE_ORBIT_CONTROLS_JS})
set(viewer_asset_files)
foreach(asset IN LISTS viewer_assets)
  string(REGEX REPLACE "^[A-Za-z0-9_]+=" "" file ${asset})
  list(APPEND viewer_asset_files ${file})
endforeach()
string(REPLACE ";" "|" viewer_assets_arg "${viewer_assets}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
          -DASSETS=${viewer_assets_arg} -P ${viewer_dir}/embed_assets.cmake
  DEPENDS ${viewer_asset_files} ${viewer_dir}/embed_assets.cmake
  COMMENT "Embedding the episode viewer's page, scripts and three.js"
  VERBATIM)
target_sources(tactex_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
target_include_directories(tactex_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
