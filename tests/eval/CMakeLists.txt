# Evaluation metrics, reports and the T2M-style evaluator: unit tests on small synthetic inputs.
foreach(name metrics report evaluator ablation)
    come_add_test(NAME test_eval_${name} LABEL unit SOURCES ${name}_test.cpp LIBS come_eval
        TIMEOUT 300)
endforeach()
# The prompt suite (format, hostile files, wording against the caption table; with ../shared,
# the unseen combinations against the archives) and the content checks on real Bandai takes.
come_add_test(NAME test_eval_prompt_suite LABEL unit SOURCES prompt_suite_test.cpp LIBS come_eval
    TIMEOUT 300)
come_add_test(NAME test_eval_synonym_perturbation LABEL unit SOURCES
    synonym_perturbation_test.cpp LIBS come_eval TIMEOUT 300)
come_add_test(NAME test_eval_content_checks LABEL data SOURCES content_checks_test.cpp
    LIBS come_eval TIMEOUT 600)
come_add_test(NAME test_eval_prompt_suite_captured LABEL data SOURCES
    prompt_suite_captured_test.cpp LIBS come_eval TIMEOUT 300)
