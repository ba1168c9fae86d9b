# ASan + UBSan for the whole build when ASPERITY_SANITIZE is on. UBSan is made
# fatal so that a sanitizer finding fails the test instead of scrolling past.
if(ASPERITY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
