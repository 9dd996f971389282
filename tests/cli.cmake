# The command line, tested by running the built binary (STYLE.md: CLI11 examples/CMakeLists.txt).
set(MASSX_BIN $<TARGET_FILE:massx>)
set(CFG ${PROJECT_SOURCE_DIR}/configs)

function(massx_cli name exit_code regex)
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} -DBIN=${MASSX_BIN} -DEXPECT=${exit_code}
           "-DREGEX=${regex}" "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
endfunction()

massx_cli(version 0 "massx 0\\.1\\.0" --version)
massx_cli(help 0 "propagate" --help)
massx_cli(help_exchange 0 "--tm" exchange --help)
massx_cli(no_subcommand 2 "subcommand")
massx_cli(unknown_option 2 "--bogus" exchange ${CFG}/paper-2.1.json --bogus)

# Every bundled scenario through every core subcommand.
file(GLOB MASSX_CONFIGS ${CFG}/*.json)
file(GLOB MASSX_GRIDS ${CFG}/sweep-*.json)
list(REMOVE_ITEM MASSX_CONFIGS ${MASSX_GRIDS})
# Every bundled sweep grid runs (to a file: sweeps refuse to overwrite one).
foreach(grid IN LISTS MASSX_GRIDS)
  get_filename_component(stem ${grid} NAME_WLE)
  add_test(NAME cli.sweep.${stem} COMMAND ${CMAKE_COMMAND} -E env bash -c
           "out=$(mktemp -u) && '${MASSX_BIN}' sweep '${grid}' --out \"$out\" && grep -q '\"status\":\"ok\"' \"$out\" && rm -f \"$out\"")
endforeach()
foreach(cfg IN LISTS MASSX_CONFIGS)
  get_filename_component(stem ${cfg} NAME_WLE)
  massx_cli(propagate.${stem} 0 "\"states\"" propagate ${cfg} --json)
  massx_cli(propagate_csv.${stem} 0 "t,x,y,z,vx,vy,vz" propagate ${cfg} --csv --body catcher)
  massx_cli(exchange.${stem} 0 "\"relative\"" exchange ${cfg} --json)
  if(stem STREQUAL "paper-3.3")
    # its throw at t_e = 925 s stops the drift only with a 99.39 s flight, below the window's
    # 100 s lower bound (issue 10: the lower bound used to be ignored)
    massx_cli(drift_stop.${stem} 1 "\"found\": 0.*no catch time t_m with t_m - t_e in \\[100, 5711\\.98"
              solve-drift-stop ${cfg} --json)
  else()
    massx_cli(drift_stop.${stem} 0 "\"solutions\"" solve-drift-stop ${cfg} --json)
  endif()
endforeach()

foreach(cfg IN LISTS MASSX_CONFIGS)
  get_filename_component(stem ${cfg} NAME_WLE)
  massx_cli(optimize_closest.${stem} 0 "\"best\"" optimize closest ${cfg} --json)
  massx_cli(optimize_min_dv.${stem} 0 "\"best\"" optimize min-dv ${cfg} --json)
endforeach()
foreach(cfg IN LISTS MASSX_CONFIGS)
  get_filename_component(stem ${cfg} NAME_WLE)
  massx_cli(error_budget.${stem} 0 "\"timing\".*\"offcenter\"" error-budget ${cfg} --json --threads 2)
endforeach()
massx_cli(error_budget_paper21 0 "linear bound .eps_t. <= 1\\.1758.*1\\.795.*capture probability"
          error-budget ${CFG}/paper-2.1.json --plan drift-stop)
massx_cli(error_budget_plan_min_dv 0 "plan from min-dv: t_e = 1817\\.07" error-budget ${CFG}/paper-3.json --plan min-dv --samples 1000)
massx_cli(error_budget_plan_no_minimum 1 "no minimum" error-budget ${CFG}/paper-3.json --plan min-time)
massx_cli(error_budget_plan_and_tm 2 "excludes" error-budget ${CFG}/paper-3.json --plan min-dv --tm 5)
massx_cli(error_budget_singular 1 "singular transfer" error-budget ${CFG}/paper-3.json --te 0 --tm 5711.9866428905325)
massx_cli(optimize_min_time_no_minimum 1 "no minimum: at t_e = 768\\.27" optimize min-time ${CFG}/paper-3.json)
massx_cli(optimize_min_time_bounded 0 "\"flight_time\\.lo\"" optimize min-time ${CFG}/paper-3.3.json --json)
massx_cli(optimize_infeasible 1 "no throw in the window stops the relative drift"
          optimize min-dv ${CMAKE_CURRENT_SOURCE_DIR}/data/optimize_infeasible.json)
massx_cli(optimize_bad_objective 2 "objective" optimize fastest ${CFG}/paper-3.json)

massx_cli(trajectory_unwritable 2 "/nonexistent/t.csv: cannot write here"
          exchange ${CFG}/paper-3.json --trajectory /nonexistent/t.csv)

# The paper's numbers through the command line.
massx_cli(paper21_roots 0 "s = u/2 = 4\\.4386.*.dv. = 0\\.8476.*s = u/2 = 7\\.6994.*.dv. = 1\\.4244"
          solve-drift-stop ${CFG}/paper-2.1.json --roots 2)
massx_cli(paper22_both_closed 0 "u = 4\\.712389"
          solve-drift-stop ${CFG}/paper-2.2.json --both-closed --roots 1)
massx_cli(paper21_both_closed_refused 1 "both orbits cannot be closed.*C1 = 10"
          solve-drift-stop ${CFG}/paper-2.1.json --both-closed)

# Bad inputs: exit code and a message naming the field (files in tests/data/bad/).
set(BAD ${CMAKE_CURRENT_SOURCE_DIR}/data/bad)
file(STRINGS ${BAD}/manifest.txt MASSX_BAD_CASES REGEX "^[^#]")
foreach(line IN LISTS MASSX_BAD_CASES)
  # file | command | exit | regex
  string(REPLACE "|" ";" parts "${line}")
  list(GET parts 0 file)
  list(GET parts 1 cmd)
  list(GET parts 2 code)
  list(GET parts 3 regex)
  string(STRIP "${file}" file)
  string(STRIP "${cmd}" cmd)
  string(STRIP "${code}" code)
  string(STRIP "${regex}" regex)
  separate_arguments(cmd_list UNIX_COMMAND "${cmd}")
  list(GET cmd_list 0 sub)
  list(REMOVE_AT cmd_list 0)
  massx_cli(bad.${file} ${code} "${regex}" ${sub} ${BAD}/${file} ${cmd_list})
endforeach()

# Issue 12: the truth block's "precision": "extended" (long double states) at an rtol below
# double's 1e-14 limit, reported in the model's description; the default is double.
set(TRUTH_EXTENDED ${CMAKE_CURRENT_SOURCE_DIR}/data/truth_extended.json)
massx_cli(truth.extended_text 0 "two-body \\+ J2 gravity, extended precision \\(long double\\).*truth +10\\.08306"
          truth ${TRUTH_EXTENDED})
# (--json by grep: its "drag": null would trip massx_cli's check for null in a result)
add_test(NAME cli.truth.precision_json COMMAND ${CMAKE_COMMAND} -E env bash -c
         "'${MASSX_BIN}' truth '${TRUTH_EXTENDED}' --json | grep -q '\"precision\": \"extended\"' && '${MASSX_BIN}' truth '${CFG}/paper-2.1-iss.json' --json | grep -q '\"precision\": \"double\"'")

# massx campaign (issue 14): the bundled reshape, its JSON and trajectory, a goal out of reach,
# a scenario without a campaign block.
set(CAMPAIGN ${CFG}/campaign-reshape.json)
massx_cli(campaign.reshape_text 0
          "1 thrower -> catcher .*2 catcher -> thrower .*total throw speed 1\\.5[0-9]* m/s; goal met.*propellant equivalent \\(Isp 220 s\\)"
          campaign ${CAMPAIGN})
massx_cli(campaign.reshape_json 0
          "\"goal\": \"reshape\",.*\"model\": \"cw\",.*\"sequence\": \\[.*\"from\": \"thrower\",.*\"from\": \"catcher\",.*\"total_dv\": 1\\.5[0-9]*,.*\"final\".*\"violations\": \\[\\],.*\"propellant_equivalent\".*\"runner_ups\": \\["
          campaign ${CAMPAIGN} --json)
add_test(NAME cli.campaign.trajectory COMMAND ${CMAKE_COMMAND} -E env bash -c
         "out=$(mktemp -u).csv && '${MASSX_BIN}' campaign '${CAMPAIGN}' --trajectory \"$out\" > /dev/null && grep -q '^t,body,x,y,z,vx,vy,vz$' \"$out\" && grep -q ',payload,' \"$out\" && grep -q ',relative,' \"$out\" && rm -f \"$out\"")
massx_cli(campaign.trajectory_unwritable 2 "cannot write"
          campaign ${CAMPAIGN} --trajectory /nonexistent-dir/t.csv)
massx_cli(campaign.unreachable 1 "goal NOT met: no sequence of at most 2 exchanges reaches the target within the limits; the closest"
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_unreachable.json)
massx_cli(campaign.unreachable_json 1 "\"met\": false,.*\"reason\": \"no sequence.*\"violations\": \\[.*\"constraint\""
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_unreachable.json --json)
massx_cli(campaign.no_block 2 "/campaign: required by campaign" campaign ${CFG}/paper-3.json)
# a reshape flown in truth: the CW sequence retargeted exchange by exchange, then its last three
# times solved so that it ends at the target in truth (issue 25: it ended at A = 101.3, B = 98.1)
massx_cli(campaign.reshape_truth 0 "in truth .two-body \\+ J2 gravity., each throw retargeted to hit, then t_m 1, t_e 2, t_m 2 solved.*2 catcher -> thrower t_e 3440.8[0-9]* s \\(\\+12.5[0-9]* s\\), t_m 4368.2.*in truth: target reached in [0-9]+ Gauss-Newton steps? \\([0-9]+ truth flights\\); flown again from the epoch as one flight: A = 100.00.*in truth: total throw speed 1.48.*final A = 100.00[0-9]* m, B = (100.00|99.99)[0-9]* m \\(target 100 m, 100 m\\), drift -?[0-9.]*e-0[4-9] m/rev"
          campaign ${CFG}/campaign-reshape-iss.json)
massx_cli(campaign.reshape_truth_json 0 "\"sequence\": \\[.*\"miss_norm\".*\"cw\": {[^\"]*\"t_e\": 3428.27.*\"truth_model\": {.*\"ok\": true,.*\"reach\": {[^\"]*\"reached\": true,[^\"]*\"moved\": \\[[^\"]*\"t_m 1\",[^\"]*\"t_e 2\",[^\"]*\"t_m 2\"[^\"]*\\],.*\"name\": \"A\",.*\"tolerance\": 0.01.*\"name\": \"drift\",.*\"tolerance\": 0.001.*\"flown_again\": {[^\"]*\"A\": (100.00|99.99)"
          campaign ${CFG}/campaign-reshape-iss.json --json)
# flights of at least 927.6 s: the CW sequence exists, the truth one that ends at the target is
# shorter, so the reach is stopped by the window, and says by how much it misses (exit 1)
massx_cli(campaign.reshape_truth_blocked 1 "in truth: FAILED: the target cannot be reached in truth by moving t_m 1, t_e 2, t_m 2: after [0-9]+ steps?, (A|B|drift) is off by -?[0-9.e-]+ (m|m/rev) \\(tolerance 0.0[01]*\\); the step is stopped by the flight window \\(t_m 2 - t_e 2 >= 927.6 s\\)"
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_truth_reach_blocked.json)
massx_cli(campaign.reshape_truth_blocked_json 1 "\"ok\": false,.*\"reason\": \"the target cannot be reached in truth.*\"reach\": {[^\"]*\"reached\": false,.*\"blocked_by\": \"the flight window \\(t_m 2 - t_e 2 >= 927.6 s\\)\""
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_truth_reach_blocked.json --json)
massx_cli(campaign.reshape_truth_breaks_a_limit 1 "exchange 2 retargeted in truth breaks a limit: its throw speed 1.279.* exceeds max_throw_speed = 1.276"
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_truth_speed_limit.json)
# the goal keep: the bundled 30 days, its JSON and trajectory, a box that cannot be held
set(KEEP ${CFG}/campaign-keep.json)
massx_cli(campaign.keep_text 0 "HELD: no violation in [0-9]+ samples; [0-9]+ exchanges, total throw speed.*propellant equivalent.*thrower -> catcher"
          campaign ${KEEP})
massx_cli(campaign.keep_json 0 "\"goal\": \"keep\",.*\"model\": \"truth\",.*\"truth_model\": {.*\"met\": true,.*\"sequence\": \\[.*\"dv_inertial\".*\"violations\": \\[\\],.*\"propellant_equivalent\""
          campaign ${KEEP} --json)
add_test(NAME cli.campaign.keep_trajectory COMMAND ${CMAKE_COMMAND} -E env bash -c
         "out=$(mktemp -u).csv && '${MASSX_BIN}' campaign '${KEEP}' --trajectory \"$out\" > /dev/null && grep -q '^t,along_track,cross_track,radial$' \"$out\" && grep -q 'throws at' \"$out\" && test $(wc -l < \"$out\") -gt 30000 && rm -f \"$out\"")
massx_cli(campaign.keep_not_held 1 "NOT HELD: the relative motion leaves the box at t = .*along_track by.*violation"
          campaign ${CMAKE_CURRENT_SOURCE_DIR}/data/campaign_keep_small_box.json)
