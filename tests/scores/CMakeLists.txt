# The classroom scores in scores/: each must be a valid score (`arabesque check` exits 0).
# The rules' warnings are printed by `arabesque check` without --quiet; the ones these scores
# still raise are explained in scores/README.md.
if(NOT TARGET arabesque)
  return()  # ARABESQUE_SERVER=OFF: there is no arabesque program to check them with
endif()

set(ARABESQUE_SCORES
  01-port-de-bras
  02-battements-tendus
  03-developpes
  04-arabesques
  05-pirouette-en-dehors
  06-changements
  07-adagio
  08-canon-for-two
)

foreach(score IN LISTS ARABESQUE_SCORES)
  add_test(NAME score.${score}
           COMMAND $<TARGET_FILE:arabesque> check --quiet scores/${score}.bmn
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(score.${score} PROPERTIES LABELS scores)
endforeach()
