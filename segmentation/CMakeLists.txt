# Interface library until its first source lands; then: add_library(hdtrack_segmentation <sources>)
# with PUBLIC include dir and PUBLIC link to hdtrack_core.
add_library(hdtrack_segmentation INTERFACE)
target_include_directories(hdtrack_segmentation INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hdtrack_segmentation INTERFACE hdtrack_core)
