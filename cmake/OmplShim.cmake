# Debian 12's OMPL 1.5.2 exports only OMPL_INCLUDE_DIRS / OMPL_LIBRARIES: give it a target.
# Its OMPL_LIBRARIES also lists the Boost development symlinks (libboost_serialization.so, ...) and
# "ode", which are absent unless the -dev packages are installed; libompl.so already links its
# own runtime dependencies, so keep only the entries that exist.
if(NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  set(_lhmp_ompl_libs "")
  foreach(_lib IN LISTS OMPL_LIBRARIES)
    if(IS_ABSOLUTE "${_lib}")
      if(EXISTS "${_lib}")
        list(APPEND _lhmp_ompl_libs "${_lib}")
      endif()
    else()
      find_library(_lhmp_found_${_lib} NAMES ${_lib})
      if(_lhmp_found_${_lib})
        list(APPEND _lhmp_ompl_libs "${_lhmp_found_${_lib}}")
      endif()
    endif()
  endforeach()
  add_library(ompl::ompl INTERFACE IMPORTED)
  set_target_properties(ompl::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${_lhmp_ompl_libs}")
endif()
