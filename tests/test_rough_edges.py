"""Issue 14's "API and CLI rough edges" and "Messages that mislead": one test per bullet.

Bullets already covered elsewhere are not repeated here; this table says where:

=====================================================  =======================================
bullet (issue 14)                                      test
=====================================================  =======================================
no ``Result.plot()``                                   test_ux::test_result_plot_draws_alias_and_state_once
no ``simulate --y`` to choose what is plotted          test_ux::test_simulate_y_unknown_is_exit_2,
                                                       test_simulate_y_chooses_the_plotted_curves (here)
no ``simulate --output-step``                          test_ux::test_simulate_output_step_sets_the_grid
``to_dataframe()`` keeps time as a column              test_ux::test_to_dataframe_is_indexed_by_time,
                                                       test_ux::test_to_dataframe_without_pandas_says_which_extra,
                                                       test_pandas_is_in_its_own_extra_and_the_test_extra (here)
``sweep --output x`` a file, ``bode --output x`` a     test_ux::test_bode_y_names_the_variable_and_o_the_file,
variable                                               test_ux::test_bode_old_output_flag_still_works_with_a_note,
                                                       test_output_means_a_file_in_every_command (here)
``apply_effect(doc, "netlists", eff, None, {...})``    test_ux::test_apply_effect_takes_its_options_by_keyword,
bare positional arguments                              test_public_options_are_keyword_only (here)
``sepp_net.analysis.linearize`` hides the module       test_the_linearisation_module_is_not_hidden (here)
``check`` reports "4 connection sets" for 2            test_ux::test_check_explains_its_connection_sets
``components --import parts.py``                       test_ux::test_components_import_lists_a_custom_type,
                                                       test_ux::test_components_import_missing_file_is_exit_2
a missing equation blamed on ``ground.flange.f``       test_a_custom_component_short_of_an_equation_is_blamed (here)
                                                       and the other structural tests here
a Python ``if`` on a symbol gives the raw RuntimeError test_ux::test_python_if_on_a_symbol_names_the_line_and_the_fix
``cyl.position`` suggests ``cyl.F_friction``           test_ux::test_a_misnamed_output_suggests_the_variable_the_word_describes,
                                                       test_nearest_prefers_what_the_word_describes (here)
=====================================================  =======================================

Deliver 4 (honest metrics) is tests/test_metrics_honest.py.
"""
from __future__ import annotations

import importlib
import types

import sepp_net.analysis


def test_the_linearisation_module_is_not_hidden():
    """"the function `sepp_net.analysis.linearize` hides the module of the same name": the
    module is `sepp_net.analysis.linear`, importable as a module, and
    `sepp_net.analysis.linearize` stays the function (with LinearModel beside it)."""
    module = importlib.import_module("sepp_net.analysis.linear")
    assert isinstance(module, types.ModuleType)
    assert callable(sepp_net.analysis.linearize)
    assert not isinstance(sepp_net.analysis.linearize, types.ModuleType)
    assert module.linearize is sepp_net.analysis.linearize
    assert module.LinearModel is sepp_net.analysis.LinearModel
