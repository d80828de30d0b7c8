# dp_net: the client's network receiver, no GL. dpfetch: a headless client
# that streams a model with it and can write what it received as a store.
add_library(dp_net STATIC src/access.cpp src/cut_draw.cpp src/endpoint.cpp src/node_cache.cpp src/receiver.cpp
  src/view_spec.cpp)
add_library(dp::net ALIAS dp_net)
set_target_properties(dp_net PROPERTIES EXPORT_NAME net)
target_include_directories(dp_net PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(OpenSSL REQUIRED) # TLS through Asio's SSL support
target_link_libraries(dp_net PUBLIC dp_protocol dp_codec PRIVATE asio OpenSSL::SSL)
install(DIRECTORY include/dp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_executable(dpfetch dpfetch.cpp)
target_link_libraries(dpfetch PRIVATE dp_net CLI11::CLI11 nlohmann_json::nlohmann_json)
dp_install(dp_net dpfetch)

# dp_http: a store on a web server read with HTTP range requests (libcurl).
# Client-side only: the server links no curl (tests/cli/check_layers.sh).
find_package(CURL REQUIRED)
add_library(dp_http STATIC src/http_response.cpp src/http_source.cpp src/range_plan.cpp)
add_library(dp::http ALIAS dp_http)
set_target_properties(dp_http PROPERTIES EXPORT_NAME http)
target_link_libraries(dp_http PUBLIC dp_net dp_store PRIVATE dp_codec CURL::libcurl)
target_link_libraries(dpfetch PRIVATE dp_http)
dp_install(dp_http)
