# Print an optspec for argparse to handle cmd's options that are independent of any subcommand.
function __fish_headingd_global_optspecs
    string join \n h/help V/version
end

function __fish_headingd_needs_command
    # Figure out if the current invocation already has a command.
    set -l cmd (commandline -opc)
    set -e cmd[1]
    argparse -s (__fish_headingd_global_optspecs) -- $cmd 2>/dev/null
    or return
    if set -q argv[1]
        # Also print the command, so this can be used to figure out what it is.
        echo $argv[1]
        return 1
    end
    return 0
end

function __fish_headingd_using_subcommand
    set -l cmd (__fish_headingd_needs_command)
    test -z "$cmd"
    and return 1
    contains -- $cmd[1] $argv
end

complete -c headingd -n "__fish_headingd_needs_command" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_needs_command" -s V -l version -d 'Print version'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "run" -d 'Run the daemon: read the module, calibrate, serve clients'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "sim" -d 'Generate a module\'s byte stream from a simulated scenario'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "demo" -d 'Simulator on a pty feeding the real daemon, with a live view and the paper\'s section 3.1 reproduced at the end'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "watch" -d 'Print the daemon\'s live stream for people'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "replay" -d 'Run a recorded byte stream through the pipeline; NDJSON to stdout'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "check-config" -d 'Check a configuration file as `run` would, touching nothing else'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "status" -d 'Ask the running daemon how it is: device, calibration, counters'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "bench" -d 'Benchmarks: accuracy on the simulator and on BROAD\'s real recordings, CPU per stage'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "calibration" -d 'The saved calibration: show, reset, export or import it'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "align" -d 'Level now: with the vehicle still and level, measure the module\'s tilt from the running daemon and store the levelling (and, with --heading-deg, the heading offset) in the configuration file'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "man" -d 'Print the man page (roff) to stdout'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "completions" -d 'Print shell completions to stdout (bash, zsh, fish, elvish, powershell)'
complete -c headingd -n "__fish_headingd_needs_command" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand run" -l config -d 'Configuration file (default: /etc/headingd/headingd.toml if present)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand run" -l device -d 'Serial device (overrides device.path)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand run" -l baud -d 'Line speed (overrides device.baud)' -r
complete -c headingd -n "__fish_headingd_using_subcommand run" -l socket -d 'Client socket (overrides output.socket)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand run" -l nmea-tcp -d 'Serve NMEA 0183 over TCP at ADDR, e.g. 127.0.0.1:10110 (overrides output.nmea_tcp)' -r
complete -c headingd -n "__fish_headingd_using_subcommand run" -l lat -d 'Latitude, degrees north, for true heading (overrides location.lat)' -r
complete -c headingd -n "__fish_headingd_using_subcommand run" -l lon -d 'Longitude, degrees east, for true heading (overrides location.lon)' -r
complete -c headingd -n "__fish_headingd_using_subcommand run" -l state-file -d 'Calibration state file (overrides calibration.state_file)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand run" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l scenario -d 'Scenario name' -r -f -a "paper\t''
aniso\t''
tumble\t''
yaw\t''
disturb\t''
relearn\t''
drive\t''
drive-rough\t''"
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l speed -d 'Times real time; 0 = as fast as the reader takes it. Default: 1 with --link, 0 with --output (a file need not wait for the clock)' -r
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l seed -d 'Noise seed' -r
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l link -d 'Make a pseudo-terminal and symlink its slave end at PATH' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l output -d 'Write the bytes to FILE instead' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l truth -d 'Write one JSON line of truth per sample to FILE' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l protocol -d 'The module\'s protocol' -r -f -a "witmotion\t''
vectornav\t''
hipnuc\t''"
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l mounting -d 'Mount the simulated module like this (the daemon then needs the same `device.mounting`), e.g. "y-forward,z-up"' -r
complete -c headingd -n "__fish_headingd_using_subcommand sim" -l no-time -d 'Do not send the module\'s time packets (0x50), as a module with the default content register does not'
complete -c headingd -n "__fish_headingd_using_subcommand sim" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand demo" -l speed -d 'Times real time (the paper\'s 200 s take 10 s at 20)' -r
complete -c headingd -n "__fish_headingd_using_subcommand demo" -l seed -d 'Noise seed' -r
complete -c headingd -n "__fish_headingd_using_subcommand demo" -l scenario -d 'Scenario name' -r -f -a "paper\t''
aniso\t''
tumble\t''
yaw\t''
disturb\t''
relearn\t''
drive\t''
drive-rough\t''"
complete -c headingd -n "__fish_headingd_using_subcommand demo" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand watch" -l socket -d 'The daemon\'s socket' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand watch" -l every -d 'When not on a terminal: seconds of sample time between lines' -r
complete -c headingd -n "__fish_headingd_using_subcommand watch" -l raw -d 'Print every record as it arrives, as JSON'
complete -c headingd -n "__fish_headingd_using_subcommand watch" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand replay" -l config -d 'Configuration file (default: /etc/headingd/headingd.toml if present)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand replay" -l protocol -d 'The module family, overriding the capture header and the configuration' -r -f -a "witmotion\t''
vectornav\t''
hipnuc\t''
auto\t''"
complete -c headingd -n "__fish_headingd_using_subcommand replay" -l state-file -d 'Continue from this calibration state if it exists, and save the state reached at the end of the file there' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand replay" -l quiet -d 'Decode and compute but write no records (for timing the core alone)'
complete -c headingd -n "__fish_headingd_using_subcommand replay" -l progress -d 'Samples, rate and time left on stderr once a second (the default when stderr is a terminal)'
complete -c headingd -n "__fish_headingd_using_subcommand replay" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand check-config" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand status" -l socket -d 'The daemon\'s socket' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand status" -l wait -d 'Longest time to listen for records, seconds' -r
complete -c headingd -n "__fish_headingd_using_subcommand status" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "accuracy" -d 'Heading accuracy of each estimator on every scenario'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "fusion-input" -d 'Write a scenario\'s samples, with the magnetometer calibrated by the *true* calibration, as CSV for an outside filter (bench/fusion_reference.py)'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "throughput" -d 'CPU time per sample of each stage (decode, calibrate, attitude, encode) and of the whole core, for every scenario and both estimators'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "broad" -d 'BROAD\'s real recordings through the pipeline: cold, warm and given calibration, VQF beside them, BROAD\'s own metrics'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "attitude" -d 'Heading, pitch and roll of each attitude mode, driving and still'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and not __fish_seen_subcommand_from accuracy fusion-input throughput broad attitude help" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from accuracy" -l seeds -d 'Noise seeds per scenario' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from accuracy" -l svg -d 'Write the paper scenario\'s error-vs-time chart here' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from accuracy" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from fusion-input" -l scenario -r -f -a "paper\t''
aniso\t''
tumble\t''
yaw\t''
disturb\t''
relearn\t''
drive\t''
drive-rough\t''"
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from fusion-input" -l seed -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from fusion-input" -l output -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from fusion-input" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from throughput" -l rounds -d 'Rounds per stage; the least time is kept' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from throughput" -l scenario -d 'One scenario only' -r -f -a "paper\t''
aniso\t''
tumble\t''
yaw\t''
disturb\t''
relearn\t''
drive\t''
drive-rough\t''"
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from throughput" -l mode -d 'The attitude mode (repeat for several rows per scenario); the default configuration\'s when not given' -r -f -a "ahrs\t''
vqf\t''
tilt\t''"
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from throughput" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -l data -d 'The directory of BROAD trials (`*.csv.gz`)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -l svg -d 'Write a bar chart of the per-trial errors here' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -l mode -d 'The attitude mode, instead of the default configuration\'s' -r -f -a "ahrs\t''
vqf\t''
tilt\t''"
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -l decimate -d 'Each block of this many rows becomes one (their mean), as a module this many times slower would give them' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -l config -d 'A configuration file whose `[attitude]` and `[magnetometer]` sections are run instead of the defaults\' (`--mode` still overrides its mode; mounting and levelling are not applied)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from broad" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l seeds -d 'Noise seeds per scenario' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l svg -d 'Write the drive\'s (seed 1) heading-error-vs-time chart here' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l gyro-delay-samples -d 'The simulated gyro this many samples late (negative: early)' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l jitter-ms -d 'Time stamp jitter of the simulated module, σ in milliseconds' -r
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l accel-timing-learn -d 'Run the `vqf` filter with `attitude.accel_timing_learn = true`'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -l averaged -d 'The simulated module sends each reading as its mean over the output period (filtered down to its rate), not at the instant'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from attitude" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "accuracy" -d 'Heading accuracy of each estimator on every scenario'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "fusion-input" -d 'Write a scenario\'s samples, with the magnetometer calibrated by the *true* calibration, as CSV for an outside filter (bench/fusion_reference.py)'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "throughput" -d 'CPU time per sample of each stage (decode, calibrate, attitude, encode) and of the whole core, for every scenario and both estimators'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "broad" -d 'BROAD\'s real recordings through the pipeline: cold, warm and given calibration, VQF beside them, BROAD\'s own metrics'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "attitude" -d 'Heading, pitch and roll of each attitude mode, driving and still'
complete -c headingd -n "__fish_headingd_using_subcommand bench; and __fish_seen_subcommand_from help" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -l config -d 'Configuration file (default: /etc/headingd/headingd.toml if present)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "show" -d 'Print the saved calibration and its quality'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "reset" -d 'Delete the saved calibration (stop the daemon first: it saves its own calibration again when it stops)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "export" -d 'Print the saved calibration as a [magnetometer.fixed] table (TOML): M and H0, for another machine\'s configuration or another tool'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "import" -d 'Save the calibration in FILE (TOML: a [magnetometer.fixed] table or top-level M and H0, e.g. from MotionCal or Magneto) as the state the daemon starts from (stop the daemon first)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "save-loop" -d 'Save two different valid states in turn, as fast as it can, until killed (for the crash test: a SIGKILL at any moment must leave one of them, never a mix)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and not __fish_seen_subcommand_from show reset export import save-loop help" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from show" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from show" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from reset" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from reset" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from export" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from export" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from import" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from import" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from save-loop" -l state-file -d 'State file (default: calibration.state_file of the configuration, else /var/lib/headingd/calibration.json)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from save-loop" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "show" -d 'Print the saved calibration and its quality'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "reset" -d 'Delete the saved calibration (stop the daemon first: it saves its own calibration again when it stops)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "export" -d 'Print the saved calibration as a [magnetometer.fixed] table (TOML): M and H0, for another machine\'s configuration or another tool'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "import" -d 'Save the calibration in FILE (TOML: a [magnetometer.fixed] table or top-level M and H0, e.g. from MotionCal or Magneto) as the state the daemon starts from (stop the daemon first)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "save-loop" -d 'Save two different valid states in turn, as fast as it can, until killed (for the crash test: a SIGKILL at any moment must leave one of them, never a mix)'
complete -c headingd -n "__fish_headingd_using_subcommand calibration; and __fish_seen_subcommand_from help" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand align" -l config -d 'Configuration file (default: /etc/headingd/headingd.toml if present)' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand align" -l socket -d 'The daemon\'s socket' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand align" -l seconds -d 'Seconds of still samples to average' -r
complete -c headingd -n "__fish_headingd_using_subcommand align" -l wait -d 'Longest time to wait for a still stretch, seconds' -r
complete -c headingd -n "__fish_headingd_using_subcommand align" -l max-rate-dps -d 'Fastest turn still counted as standing still, degrees/s' -r
complete -c headingd -n "__fish_headingd_using_subcommand align" -l heading-deg -d 'The vehicle\'s true heading now (from a chart, a GNSS compass, a landmark): store the heading offset that makes headingd read it' -r
complete -c headingd -n "__fish_headingd_using_subcommand align" -l dry-run -d 'Print what would be stored; write nothing'
complete -c headingd -n "__fish_headingd_using_subcommand align" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand man" -l dir -d 'Write headingd.1 and one headingd-<subcommand>.1 per subcommand into this directory instead of printing headingd.1' -r -F
complete -c headingd -n "__fish_headingd_using_subcommand man" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand completions" -s h -l help -d 'Print help'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "run" -d 'Run the daemon: read the module, calibrate, serve clients'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "sim" -d 'Generate a module\'s byte stream from a simulated scenario'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "demo" -d 'Simulator on a pty feeding the real daemon, with a live view and the paper\'s section 3.1 reproduced at the end'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "watch" -d 'Print the daemon\'s live stream for people'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "replay" -d 'Run a recorded byte stream through the pipeline; NDJSON to stdout'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "check-config" -d 'Check a configuration file as `run` would, touching nothing else'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "status" -d 'Ask the running daemon how it is: device, calibration, counters'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "bench" -d 'Benchmarks: accuracy on the simulator and on BROAD\'s real recordings, CPU per stage'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "calibration" -d 'The saved calibration: show, reset, export or import it'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "align" -d 'Level now: with the vehicle still and level, measure the module\'s tilt from the running daemon and store the levelling (and, with --heading-deg, the heading offset) in the configuration file'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "man" -d 'Print the man page (roff) to stdout'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "completions" -d 'Print shell completions to stdout (bash, zsh, fish, elvish, powershell)'
complete -c headingd -n "__fish_headingd_using_subcommand help; and not __fish_seen_subcommand_from run sim demo watch replay check-config status bench calibration align man completions help" -f -a "help" -d 'Print this message or the help of the given subcommand(s)'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from bench" -f -a "accuracy" -d 'Heading accuracy of each estimator on every scenario'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from bench" -f -a "fusion-input" -d 'Write a scenario\'s samples, with the magnetometer calibrated by the *true* calibration, as CSV for an outside filter (bench/fusion_reference.py)'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from bench" -f -a "throughput" -d 'CPU time per sample of each stage (decode, calibrate, attitude, encode) and of the whole core, for every scenario and both estimators'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from bench" -f -a "broad" -d 'BROAD\'s real recordings through the pipeline: cold, warm and given calibration, VQF beside them, BROAD\'s own metrics'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from bench" -f -a "attitude" -d 'Heading, pitch and roll of each attitude mode, driving and still'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from calibration" -f -a "show" -d 'Print the saved calibration and its quality'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from calibration" -f -a "reset" -d 'Delete the saved calibration (stop the daemon first: it saves its own calibration again when it stops)'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from calibration" -f -a "export" -d 'Print the saved calibration as a [magnetometer.fixed] table (TOML): M and H0, for another machine\'s configuration or another tool'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from calibration" -f -a "import" -d 'Save the calibration in FILE (TOML: a [magnetometer.fixed] table or top-level M and H0, e.g. from MotionCal or Magneto) as the state the daemon starts from (stop the daemon first)'
complete -c headingd -n "__fish_headingd_using_subcommand help; and __fish_seen_subcommand_from calibration" -f -a "save-loop" -d 'Save two different valid states in turn, as fast as it can, until killed (for the crash test: a SIGKILL at any moment must leave one of them, never a mix)'
