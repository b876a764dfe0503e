# test_cache.reset: empty the tests' shared module caches (DIR), then, when SEED is set, copy
# in the caches of that folder (an error if it is not one). Run as `cmake -DDIR=... -DSEED=... -P`.
if(NOT DIR)
  message(FATAL_ERROR "reset_test_cache.cmake: DIR is not set")
endif()
file(REMOVE_RECURSE "${DIR}")
if(SEED)
  if(NOT IS_DIRECTORY "${SEED}")
    message(FATAL_ERROR "reset_test_cache.cmake: SEED ${SEED} is not a folder")
  endif()
  file(MAKE_DIRECTORY "${DIR}")
  file(COPY "${SEED}/" DESTINATION "${DIR}")
  message(STATUS "test caches start from ${SEED}")
endif()
