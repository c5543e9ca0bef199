# Warning flags every fdem target gets: -Wall -Wextra clean is a project rule.
add_library(fdem_warnings INTERFACE)
target_compile_options(fdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
