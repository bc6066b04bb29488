# The camera component: the renderer, a recorded sequence or cv::VideoCapture as a graph source.
if(TARGET tipflow_sequence_io)
  tipflow_add_component(NAME tipflow_component_camera
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/src/camera_component.cpp
    LIBS tipflow_sim_render tipflow_sequence_io opencv_imgproc opencv_videoio)
endif()
