# Debian 12's OMPL 1.5.2 exports only OMPL_INCLUDE_DIRS / OMPL_LIBRARIES: give it a target.
if(NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  add_library(ompl::ompl INTERFACE IMPORTED)
  set_target_properties(ompl::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()
