# The `handkin` command: main.cpp and one cmd_<name>.cpp per subcommand.
file(GLOB HANDKIN_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(handkin main.cpp ${HANDKIN_CMD_SOURCES})
target_link_libraries(handkin PRIVATE handkin::eval handkin::calib handkin::estimator handkin::sim
  handkin::io handkin::model CLI11::CLI11 fmt::fmt Threads::Threads glog::glog)
handkin_set_warnings(handkin)
install(TARGETS handkin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
