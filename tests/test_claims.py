"""Every number the documentation states as measured, the test that checks it, and at what tolerance.

Each row: the claim (where it is stated), the test (``module::function``; ``[slow]`` runs
only with ``-m slow``), the tolerance as asserted, and the value measured when the row was
written.  A tolerance sits within 10x of the stated number (an error bound at most 10x the
error, a value within 10x of its stated precision); a number that no test checks is not
stated.  The tests below check that every test named here exists, so the table cannot point
at a test that was renamed or removed, and that every number a row's claim quotes (a decimal
or a power of ten) is stated in the README or a Markdown page of ``docs/`` (the guides), so
the table cannot quote a number the documentation no longer states.  Performance numbers
(``bench``'s steps and periods a second, wall times) are measurements of the machine, not
claims of the physics, and are not listed.

=======================================================================  ==============================================================================  =========================  ==========================
claim (as the README or a guide states it)                               test                                                                            tolerance                  measured
=======================================================================  ==============================================================================  =========================  ==========================
reduced one-period error on the attractors (Ranges and limits)           test_reduced::test_accuracy_against_dop853_reference                           4e-11 relative             2.3e-14 .. 3.6e-12
JACOBIAN against central differences of eq 12                            test_reduced::test_jacobian_against_central_differences_of_the_rhs             3e-10 relative             3.6e-11
Fig 2 reduced p: 0.24517 after 1000 periods, 0.24558 after 2000-3000     test_reduced::test_fig2_numerics_averaged_and_eq22_agree                        5e-6 absolute              0.245170, 0.245581
eq 22's steady p 0.24770, 0.86 % above the numerics                      test_reduced::test_fig2_numerics_averaged_and_eq22_agree                        5e-6 absolute              0.247700
report row fig02 (the README's example): eq 18 vs eq 12, 0.74 %          test_figures::test_report_numbers                                               < 2 %                      0.74 %
eq 18 = the sympy-derived averaged equation                              test_derivation::test_averaged_rhs_is_the_derived_eq18                          1e-12 of the terms         2e-16
eq 18 integrated = scipy on the derived equation, 1000 periods           test_derivation::test_integrated_eq18_against_scipy_on_the_derived_equation    1e-9 relative              1.6e-12 .. 1.5e-10
eq 22's residual in eq 18 = the terms eq 21 neglects                     test_derivation::test_eq22_residual_is_the_neglected_terms_of_eq21             1e-9 relative              round-off
full body vs reduced: every *_rel_err (validate)                         test_crossval::test_regular_regime_100_periods                                  5e-8                       3.9e-15 .. 5.0e-9
full body vs reduced, Fig 5b/10g/11c/13b, strong friction                test_crossval::test_chaotic_and_other_regimes_short_horizon                     5e-8                       4.6e-11 .. 1.9e-9
constraint residual <= 3.1e-10, drive residual <= 4.0e-10                test_crossval::test_regular_regime_100_periods                                  4e-9                       3.1e-10, 4.0e-10
period-5 cycle at mu = 0.83: the same cycle to 5e-8                      test_statistics::test_periodic_window_same_cycle                                5e-7                       5.19e-8
Fig 10g statistics on 50 common segments (exp., RMS p, q, sigma**2)      test_statistics::test_chaotic_attractor_fig10g_on_common_segments               5 %, 3 %, 3 %, 3 %         +2.8 %, +1.1 %, +1.6 %, -1.3 %
Fig 10g statistics, energy distance on common segments                   test_statistics::test_chaotic_attractor_fig10g_on_common_segments               2e-3                       9.7e-4
Fig 10g, 8000 periods: 0.9216/0.9139, 1.9456/1.9478, 0.4775/0.4805, s2   test_statistics::test_chaotic_attractor_fig10g_paper_size [slow]                1 % a value; 3 errors      as stated
Fig 10g, 8000 periods: energy distance 1.14e-4, floor 3.89e-4            test_statistics::test_chaotic_attractor_fig10g_paper_size [slow]                20 %                       as stated
full-body chart vs reduced chart, 3 x 3 around Fig 10g, common segment   test_fullbody_charts::test_fullbody_chart_exponents_agree_with_the_reduced_chart 0.05 a point, 0.01 mean   0.021, 0.002
exponents at Fig 10g/11a/11c = the map differentiated numerically        test_chaos::test_exponents_against_the_map_differentiated_numerically          1e-5 relative              5e-11, 4.5e-7, 2.8e-8
monodromy = scipy's variational equations with a numerical Jacobian      test_chaos::test_monodromy_against_scipy_variational_equations_with_a_numerical_jacobian  1e-9 relative   1e-11
two-trajectory exponent = tangent exponent on the same orbit             test_chaos::test_largest_exponent_against_two_nearby_trajectories               1e-6 relative              1e-8
Kaplan-Yorke 1.54 (Fig 11a), 1.17 (Fig 11c), the paper's                 test_chaos::test_kaplan_yorke_paper_values_fig11                                0.05, 0.02                 1.527, 1.165
Fig 11c D_KY 1.1645 printed by lyapunov (the README's example)           test_chaos::test_kaplan_yorke_paper_values_fig11                                0.02                       1.165
Fig 11a ensemble: L1 0.22907(75), L2 -0.4261(27), D_KY 1.5376(38), 32    test_ensemble::test_ensemble_spread_agrees_with_independent_runs_fig11a          the stated errors          as stated
Fig 11a: spreads 0.0042/0.0142 (ensemble), 0.0040/0.0137 (8 runs)        test_ensemble::test_ensemble_spread_agrees_with_independent_runs_fig11a          10 %                       as stated
Fig 11a: single runs' stderr 0.0016-0.0027 (six), 0.0048, 0.0066         test_ensemble::test_ensemble_spread_agrees_with_independent_runs_fig11a          20 %                       0.00158 .. 0.00657
Fig 11a: per-start batch-means error median 0.0026, max 0.017, rms       test_ensemble::test_ensemble_spread_agrees_with_independent_runs_fig11a          20 %                       as stated
Fig 10d: starts split 16/16 between two chaotic attractors 0.3 apart     test_ensemble::test_ensemble_finds_the_two_coexisting_asymmetric_attractors_fig10d exact counts          16, 16
Fig 11b basins: 96.93 / 2.77 / 0.30 %, L1 0.00205, 307 continued         test_ensemble::test_fig11b_basin_shares_at_full_size [slow]                     2e-4 a share               as stated
Fig 9: symmetry loss near mu = 0.765, period 2 at 0.806, 4 at 0.811      test_chaos::test_fig9_symmetry_loss_near_0_765_then_period_doubling              0.003                      0.7649-0.7669
native model, plain MuJoCo, 10 periods: momentum 2.5e-5 relative         test_knives::test_sleigh_native_runs_forward_without_callback                   2e-4                       2.5e-5
knives at Fig 2, 20 periods: p 1.6e-5/1.6e-1/3.8e-5, F, q                test_knives::test_fig2_twenty_periods_at_the_recommended_settings               20 %                       as stated
damper p error against k, 1600 and 6400 steps; 100 periods at k = 1000   test_knives::test_damper_error_against_k                                        20 %                       as stated
damper order 1.0-1.5 between k = 30 and 300 (5.2e-4, 2.6e-5)             test_knives::test_damper_converges_at_first_order                               20 % a level               5.2e-4, 2.6e-5
Fig 2, 2000 periods: steady p, p, F errors, slips, F/k, normal force     test_knives::test_fig2_steady_level_over_2000_periods [slow]                    5e-5 / 20 % / 2 %          as stated
damper slip = F/k at Fig 2: 4.7e-3/1.5e-3 at 1600/6400, slip 1.02e-5     test_knives::test_damper_slip_equals_eq10a_force_over_k_at_fig2                 <= 1e-2; 20 %, 2 %, 5 %    4.70e-3, 1.51e-3, 1.021e-5
damper F = -k times the slip to 1.1e-3; end axis adds u*w*h              test_knives::test_the_slip_is_read_on_the_axis_of_the_last_steps_start          3e-3; 1e-4                 1.1e-3; 2.7e-6
contact slip -u*w*(tc/2-h): 0.019-0.032, 2.9-3.1, 13-15 h, tc 2-32 stpstest_knives::test_a_contacts_slip_is_its_time_constant_less_a_step              0.1, 0.2 abs; 10 %         0.019..0.032, 2.86..3.06, 13.2..15.0
realize damper (yoke): 9 errors, order 1.18 over 5 points, floor 2.1e-4  test_knives::test_realize_damper_table_at_fig2 [slow]                           20 %, 0.1                  as stated
contacts: friction a capacity (wheel 2.6e-4), skate slip order 1.24    test_knives::test_realize_contacts_friction_is_a_capacity_and_solref_the_stiffness [slow]  20 %, 0.1     as stated
exact drive: k = 10 and 100 at 1600 steps, 9.85e-3 and 9.60e-4           test_knives::test_damper_prescribed_converges_at_order_one                      20 %                       9.85e-3, 9.60e-4
exact drive table (1600, 4000, 16000 steps) and its orders               test_knives::test_damper_prescribed_table_at_fig2 [slow]                        20 %, 0.1                  as stated
exact drive: drive residual 3e-19                                        test_knives::test_damper_prescribed_drive_is_exact_and_runs_repeat_bit_identically  3e-18              3e-19
exact drive: q error 2.0e-3 / 8.1e-4 at 1600 / 4000 steps                test_knives::test_damper_prescribed_q_error_is_first_order_in_the_step          20 %                       2.04e-3, 8.12e-4
exact drive at Fig 10g, 5 periods: 0.20, 0.099, 0.065                    test_knives::test_damper_prescribed_at_fig10g_falls_with_k                      20 %                       as stated
exact drive at Fig 10g, 2000 periods, k = 1e5: 0.9303/0.8949, s2 219.0   test_knives::test_damper_prescribed_at_fig10g_statistics [slow]                 2 % a value; 2, 3 errors   as stated
wheel at Fig 10g, 8 x 2 periods: exponent -25 %, RMS p -3.7 %            test_knives::test_statistics_on_a_physical_knife                               35 %, 6 %                  -25 %, -3.7 %
skate with a cone too small (friction 0.1) lifts off at Fig 10g          test_knives::test_statistics_report_a_blade_that_lifts_off_at_fig10g            > 1/2 lifted, < 1/4 RMS p  0.94 lifted, 0.17 x
skate at N = 4 stays down at Fig 10g; wheel off the floor 56 %           test_knives::test_skate_stays_down_at_fig10g_at_its_default_load                0 / 20 %                   0, 0.5625
lighter skate at Fig 10g: N = 1 2.8-4.7 %, N = 0.01 98.8-100 %           test_knives::test_a_lighter_skate_lifts_off_at_fig10g_over_shifted_starts       range, median 25 %         0.028-0.047, 0.9875-1
skate on MuJoCo 4.2 (noslip 1): Fig 2 F error 0.0107, slip 1.57e-7       test_knives::test_the_skate_with_noslip_holds_fig2s_force_to_2_percent          2 %, 10 %                  0.01069, 1.57e-7
skate before 4.2 (no noslip): Fig 2 F error 0.064-0.36                   test_knives::test_the_skates_force_before_mujoco_4_2_is_noise                   0.03-0.6, median           0.064-0.36
skate at knife8: floor 0.0777 the servo's (lag 7.6e-3), 0.0069 at 3200  test_knives::test_at_knife8_the_skates_floor_is_the_cranks_servo_not_its_contact  10 %, 20 %                 0.0777, 7.6e-3, 0.0069
skate at N = 4, 2000 periods: never lifted (Fig 2, 10g), use 0.56        test_knives::test_skate_stays_down_over_2000_periods [slow]                     0, 0.02, |F| 1 %           0, 0.560, 25.7
noslip: skate along-blade 1.3 x N and stops; wheel p moves 1e-8          test_knives::test_noslip_before_mujoco_4_2_stops_the_skate               1-2 x N, 2e-3, 5e-8        1.33, -0.014, 1.06e-8
skate's drag: 10-period p error 0.150/3.75e-2/3.72e-3/3.42e-4; Fig 10g  test_knives::test_skate_drag_along_the_blade_grows_with_the_load                20 %                       0.150 .. 3.42e-4, 4.66e-5
damper k = 1000 at Fig 10i: 1600 steps stop, auto 4800 (1920 holds)      test_knives::test_default_steps_suit_the_damper_at_the_point                    exact                      4800
contacts at 2h, Fig 10g: 0.254, 0.125, 0.0637 / 0.274, 0.139, 0.0717     test_knives::test_contact_knives_converge_at_first_order_in_the_step_at_a_time_constant_of_2h  5 %, order 0.9-1.1         as stated
invariant curve near Fig 11b: L1 0.0024, L1_late 0.0003 +- 0.0014        test_chaos::test_a_quasi_periodic_curve_is_not_chaos_and_has_no_dimension       > 0.002; 3 errors < 0.01   0.0024; 0.0003 +- 0.0014
edge of chaos mu 0.29, s 0.74: L1 0.022 +- 0.0035 over 4000, half step   test_chaos::test_a_small_exponent_is_checked_over_4T_and_at_half_the_step       0.015 .. 0.03              0.0216 +- 0.0035
Fig 11c under the rule: chaotic, D_KY 1.165                              test_chaos::test_a_chaotic_attractor_stays_chaotic_with_its_dimension           0.01                       1.1647
knife8: 4 of 300 not chaotic, bound 3.0 %; Fig 11c 0, 0.99 %            test_sensitivity::test_robust_reports_the_nonchaotic_share_with_its_bound       exact counts; 5e-4         4, 0.0303; 0, 0.0099
Fig 10g 19 of 300 not chaotic, Fig 11a 4 (period 35)                     test_sensitivity::test_fig10g_and_fig11a_have_periodic_windows_in_their_boxes   exact counts               19; 4
0 of 300 bounds the share by 0.99 % (one-sided 95 %)                     test_sensitivity::test_share_bound_is_the_one_sided_binomial_bound              1e-9 relative              0.00994
equivalent change: mu +-0.5 % fit as +0.20 / -0.74 % (+- 0.17)           test_sensitivity::test_equivalent_parameter_search_recovers_a_known_change      3 errors                   +0.20, -0.74
the exact multiplier passes the band on both segment sets                test_sensitivity::test_ideal_knife_passes_on_two_sets_through_the_cli           pass                       pass
scrutiny: each claim's verdict at its caption point = the quick report's  test_figures::test_every_claim_of_the_report_is_a_claim_with_the_rows_verdict   exact                      41 of 41
scrutiny shares of 64 (1 .. 0.11), fragile claims (scrutinize)           test_scrutiny::test_report_robustness_shares [slow]                            2 points of 64             as stated
scrutiny Fig 11b: holds from mu 0.2159, s 0.6152 (0.139), D_KY 1.85      test_scrutiny::test_fig11b_holds_at_the_edge_of_the_chaotic_region              1e-3, 3e-3, 0.05           0.21586, 0.61523, 0.139
scrutiny Fig 11b: mu 0.2552, s 0.7267 holds over 5000 periods only        test_scrutiny::test_fig11b_holds_at_the_edge_of_the_chaotic_region              1e-3                       0.25517, 0.72666
scrutiny Fig 11b: share 0.98, misprints s = 0.65 and s = 0.5 hold        test_scrutiny::test_fig11b_holds_at_the_edge_of_the_chaotic_region             2 points of 64, exact      0.984
scrutiny Fig 5b: holds from s = 0.00629 (0.26), share 0.83, Fig 5c's s   test_scrutiny::test_the_search_results_command_reproduces_its_row              1e-4, 0.02, 2 of 64        0.0062918, 0.262, 0.828
scrutiny Fig 7: s = 0.00316 +- 0.00032 gives sigma**2 = 5.3e5            test_scrutiny::test_fig7_open_parameter_gives_the_papers_sigma2                3e-4, stderr 1e-4..1e-3   0.00316, 0.00032
scrutiny Fig 7: 4.55e5 at s = 0.00316, N = 1000 directly                 test_scrutiny::test_fig7_open_parameter_gives_the_papers_sigma2                1e4                        4.55e5
scrutiny Fig 7: holds from s = 0.00316 (0.069); no misprint holds        test_scrutiny::test_nearest_holding_points_of_fig3_fig7_and_fig11b_basins [slow]  1e-4, 2e-3              0.0031602, 0.0691
scrutiny Fig 3: holds from nu1 0.00113, eps 0.296 (0.014); nu1 = 0.002   test_scrutiny::test_nearest_holding_points_of_fig3_fig7_and_fig11b_basins [slow]  1e-4, 0.01, 2e-3        0.0011272, 0.2959, 0.0135
scrutiny Fig 11b basins: mu 0.2561, s 0.7352 (0.016), 7 of 21 misprints  test_scrutiny::test_nearest_holding_points_of_fig3_fig7_and_fig11b_basins [slow]  1e-3, 2e-3, exact       0.25611, 0.73516, 0.0161
your model: an SI sleigh's parameters as written, to 1e-9                test_user::test_an_si_model_in_its_own_names_gives_the_parameters_it_was_written_with  1e-9 absolute              round-off
your model: a moved and turned copy reads the same, to 1e-12             test_user::test_a_moved_and_turned_copy_reads_the_same                          1e-12 absolute             round-off
your model: the wheel, skate, native models read as Fig 2, I0 1e-9 above  test_user::test_the_physical_knives_models_read_with_their_parts_listed         1.1e-9; 1e-3 of the 1e-9   1.0e-9
your model, exact knife: eq 12 to 2.6e-8 from rest, 7.1e-10 from 0.5, 0.1  test_user::test_the_users_model_with_the_exact_knife_agrees_with_the_reduced_model  2e-7                       2.6e-8, 7.1e-10
your model, exact knife: sleigh_wheel.xml, sleigh_native.xml to 1.4e-10  test_user::test_the_projects_physical_models_with_the_exact_knife_agree         1.4e-9                     1.4e-10
your model, exact knife: a platform on a free joint, 7.1e-10             test_user::test_a_platform_on_a_free_joint_is_held_planar                       7e-9                       7.1e-10
your model, own damper: slip 2.31e-4, 2.31e-5, 2.31e-6 at k = 100..10000  test_user::test_the_models_own_damper_converges_as_the_projects_own           2 %; 1 % of the project's  as stated
your model, own damper: q, F errors within 7 %, 0.6 % of the project's    test_user::test_the_models_own_damper_converges_as_the_projects_own           10 %, 1 %                  as stated
your model, own damper: p error 1.8e-4, 2.2e-5, 1.0e-5, falling with k    test_user::test_the_models_own_damper_converges_as_the_projects_own           falling 5x, 1.8x           as stated
your model, servo lag: the closed form to 0.14 %, 1e-4; p 3.6e-4, 1.1e-4  test_user::test_a_servo_lags_as_a_critically_damped_second_order_system       1.4 %; falling 2.5x        as stated
your model, damper and servo: lag 3.0e-3, F 1.1e-2 over 20 periods        test_user::test_the_example_model_with_its_own_knife_and_servo                  0.1 %, 10 %                3.0e-3, 1.12e-2
=======================================================================  ==============================================================================  =========================  ==========================
"""

import ast
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))


def _tests_in(module: str) -> set[str]:
    # the table names a test module by its file name, wherever its layer's folder is
    (path,) = [
        os.path.join(d, f"{module}.py") for d, _, fs in os.walk(HERE) if f"{module}.py" in fs
    ]
    with open(path) as f:
        tree = ast.parse(f.read())
    return {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}


def test_every_test_in_the_table_exists():
    named = re.findall(r"\b(test_\w+)::(test_\w+)", __doc__)
    assert len(named) >= 40
    missing = [f"{m}::{t}" for m, t in named if t not in _tests_in(m)]
    assert not missing, missing


# a decimal (0.913, 1.2e-4) or a power of ten (5e-8), not a count or a figure's number
_NUMBER = re.compile(r"(?<![\w.])(\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+)(?![\w.])")


def test_every_number_a_claim_quotes_is_stated_in_the_docs():
    from conftest import docs_text

    text = docs_text()
    rows = [r for r in __doc__.splitlines() if re.search(r"\btest_\w+::test_\w+", r)]
    assert len(rows) >= 40
    width = __doc__.split("\n=", 1)[1].split(" ", 1)[0].count("=") + 1  # the claim column
    quoted = [(n, r[:width].strip()) for r in rows for n in _NUMBER.findall(r[:width])]
    assert len(quoted) >= 60
    unstated = [
        (n, claim)
        for n, claim in quoted
        if not re.search(r"(?<![\w.])" + re.escape(n) + r"(?!\d)", text)
    ]
    assert not unstated, unstated
