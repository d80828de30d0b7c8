# dpserve: the Asio TCP server over read-only stores. dp_server holds all of
# it but main(), so the stream tests can run a server in-process.
add_library(dp_server STATIC
  catalog.cpp chunk_scheduler.cpp connection.cpp connection_manager.cpp request_handler.cpp server.cpp
  session_machine.cpp)
target_include_directories(dp_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The catalog builds a missing store from a built-in model (dp::builder).
target_link_libraries(dp_server PUBLIC dp_protocol dp_builder asio)

add_executable(dpserve main.cpp)
target_link_libraries(dpserve PRIVATE dp_server CLI11::CLI11)
dp_install(dpserve)
