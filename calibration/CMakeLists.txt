# Interface library until its first source lands; then: add_library(hdtrack_calibration <sources>)
# with PUBLIC include dir and PUBLIC link to hdtrack_core.
add_library(hdtrack_calibration INTERFACE)
target_include_directories(hdtrack_calibration INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hdtrack_calibration INTERFACE hdtrack_core)
