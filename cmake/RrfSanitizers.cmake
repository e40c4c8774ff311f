# Sanitizers are applied to the whole build tree of a sanitizer preset. Qt-based layers are not part of
# those presets (they configure with RRF_BUILD_GUI=OFF), so core and hw are what gets checked.
if(RRF_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(RRF_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT RRF_SANITIZE STREQUAL "")
  message(FATAL_ERROR "RRF_SANITIZE must be '', 'address' or 'thread', not '${RRF_SANITIZE}'")
endif()
