# Iridium SBD binary codecs (pure C++, no I/O): heading schedules (MT) and position reports (MO).
add_library(hh_wire sbd.cc crc.cc)
target_link_libraries(hh_wire PUBLIC hh_planning)
