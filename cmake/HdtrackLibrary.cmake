# hdtrack_public_library(<target> <name>): makes a module library usable from the build
# tree and when installed: public include paths for both, the hdtrack::<name> alias
# (the same name find_package(hdtrack) gives), its headers installed, and the target
# added to the exported set.
function(hdtrack_public_library target name)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(hdtrack::${name} ALIAS ${target})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
  set_property(GLOBAL APPEND PROPERTY HDTRACK_EXPORTED_LIBRARIES ${target})
endfunction()
