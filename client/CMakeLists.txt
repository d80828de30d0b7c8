# The client: dp_client (images, metrics, normal maps, splat radii, reference
# tessellation; no GL), dp_render (the OpenGL 4.5 renderer and its contexts),
# and the dpview and dpcompare programs.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 CONFIG REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(dp_client STATIC
  src/image.cpp
  src/image_compare.cpp
  src/normal_maps.cpp
  src/reference_mesh.cpp
  src/reference_point_set.cpp
  src/splat_radius.cpp)
add_library(dp::client ALIAS dp_client)
set_target_properties(dp_client PROPERTIES EXPORT_NAME client)
target_include_directories(dp_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dp_client PUBLIC dp_surface dp_mesh dp_store PRIVATE PkgConfig::STB)

add_library(dp_render STATIC
  src/frame_timing.cpp
  src/gl_context.cpp
  src/renderer.cpp
  src/shaders.cpp
  src/window.cpp)
add_library(dp::render ALIAS dp_render)
set_target_properties(dp_render PROPERTIES EXPORT_NAME render)
target_link_libraries(dp_render PUBLIC dp_client PRIVATE PkgConfig::EPOXY OpenGL::OpenGL OpenGL::EGL glfw)

add_executable(dpview app/dpview.cpp)
target_link_libraries(dpview PRIVATE dp_render dp_net dp_http dp_surface CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(dpcompare app/dpcompare.cpp)
target_link_libraries(dpcompare PRIVATE dp_client CLI11::CLI11 nlohmann_json::nlohmann_json)

dp_install(dp_client dp_render dpview dpcompare)
install(DIRECTORY include/dp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
