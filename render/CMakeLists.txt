# Interface library until its first source lands; then: add_library(hdtrack_render <sources>)
# with PUBLIC include dir and PUBLIC link to hdtrack_core.
add_library(hdtrack_render INTERFACE)
target_include_directories(hdtrack_render INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hdtrack_render INTERFACE hdtrack_core PkgConfig::OSMESA)
