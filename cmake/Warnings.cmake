# Project-wide warning and sanitizer flags (the project style guide, "Build").
set(FP_WARNINGS
  -Wall -Wextra -Wconversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes
  -Wpointer-arith -Wcast-align -Wwrite-strings -Wundef -Wformat=2 -Wvla
  -Wdouble-promotion -Wnull-dereference)
add_compile_options(${FP_WARNINGS})
if(WERROR)
  add_compile_options(-Werror)
endif()
if(SANITIZER)
  add_compile_options(-fsanitize=${SANITIZER} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SANITIZER})
endif()
