# The command outputs quoted in README.md and docs/ against the built binary
# (tools/docs_check.py; `make docs` rewrites the stale ones).
function(exmo_add_docs_test)
  if(NOT Python3_Interpreter_FOUND)
    message(STATUS "exmo: no Python 3 interpreter, so the quoted command outputs are not checked")
    return()
  endif()
  add_test(NAME Docs.QuotedOutputsMatchTheBinary
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/docs_check.py
      --build $<TARGET_FILE_DIR:exmo_cli>)
  set_tests_properties(Docs.QuotedOutputsMatchTheBinary PROPERTIES TIMEOUT 300)
  # The check itself fails on a stale quote: a file whose quoted output is wrong.
  add_test(NAME Docs.CheckFindsAStaleQuote
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/docs_check.py
      --build $<TARGET_FILE_DIR:exmo_cli> tests/data/docs/stale.md)
  set_tests_properties(Docs.CheckFindsAStaleQuote PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "tests/data/docs/stale.md:5: the quoted output differs.*-mid21t\n\\+mid20t.*docs_check: 1 quoted output is stale")
endfunction()
