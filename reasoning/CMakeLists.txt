# Global reasoning: MLLM providers over libcurl, prompts, answer parsing, strategies, ensemble,
# the builtin:prior baseline and the decision cache in the bundle.
file(GLOB REASONNAVI_PROMPT_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prompts/*.txt)
list(SORT REASONNAVI_PROMPT_FILES)
set(REASONNAVI_EMBEDDED_PROMPTS ${CMAKE_CURRENT_BINARY_DIR}/embedded_prompts.cpp)
add_custom_command(
  OUTPUT ${REASONNAVI_EMBEDDED_PROMPTS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${REASONNAVI_EMBEDDED_PROMPTS}
          "-DPROMPTS=${REASONNAVI_PROMPT_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedPrompts.cmake
  DEPENDS ${REASONNAVI_PROMPT_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedPrompts.cmake
  COMMENT "Embedding reasoning prompt templates"
  VERBATIM)

reasonnavi_add_module(reasoning
  SOURCES
    src/answer.cpp
    src/batch.cpp
    src/bundle_store.cpp
    src/prior.cpp
    src/reasoner.cpp
    src/chat.cpp
    src/http_curl.cpp
    src/model.cpp
    src/prompts.cpp
    src/retry.cpp
    ${REASONNAVI_EMBEDDED_PROMPTS}
  DEPS core cache preprocess
  PRIVATE_LIBS CURL::libcurl nlohmann_json::nlohmann_json yaml-cpp OpenSSL::Crypto
)
# The templates are embedded (the installed binary needs no files); installed for reference and
# for users who write their own. OpenSSL::Crypto is libssl-dev, a dependency of libcurl4-openssl-dev.
install(FILES ${REASONNAVI_PROMPT_FILES} DESTINATION ${REASONNAVI_INSTALL_DATADIR}/prompts)
install(FILES models.example.yaml DESTINATION ${REASONNAVI_INSTALL_DATADIR})
