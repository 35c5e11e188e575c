<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="faultpid fault injection (phi_p, phi_v, phi_a for the plant&apos;s fault inputs)" guid="{b27ac46e-2ebb-0458-173f-22cfd193fc9b}" description="Fault signals for the 3-joint robot of resources/robot.json (joints joint1, joint2, joint3): a held table and bias, drift and noise scenarios" version="0.1.0" generationTool="faultpid 0.1.0 (fmi2-layer)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="faultpid_faults" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="faultpid_faults" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.m/s">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Calls that change the mode or the time of the instance"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logAll" description="Every message"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="table" valueReference="1" description="0: no table (this FMU carries no resources/faults.csv; package one with faultpid fmu build --faults)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0" max="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="phi_p_bias[1]" valueReference="2" description="Bias of the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="phi_p_bias[2]" valueReference="3" description="Bias of the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="phi_p_bias[3]" valueReference="4" description="Bias of the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="phi_v_bias[1]" valueReference="5" description="Bias of the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="phi_v_bias[2]" valueReference="6" description="Bias of the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="phi_v_bias[3]" valueReference="7" description="Bias of the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="phi_a_bias[1]" valueReference="8" description="Bias of the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="phi_a_bias[2]" valueReference="9" description="Bias of the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="phi_a_bias[3]" valueReference="10" description="Bias of the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="phi_p_bias_onset[1]" valueReference="11" description="Onset time of the bias of the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="phi_p_bias_onset[2]" valueReference="12" description="Onset time of the bias of the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="phi_p_bias_onset[3]" valueReference="13" description="Onset time of the bias of the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="phi_v_bias_onset[1]" valueReference="14" description="Onset time of the bias of the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="phi_v_bias_onset[2]" valueReference="15" description="Onset time of the bias of the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="phi_v_bias_onset[3]" valueReference="16" description="Onset time of the bias of the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="phi_a_bias_onset[1]" valueReference="17" description="Onset time of the bias of the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="phi_a_bias_onset[2]" valueReference="18" description="Onset time of the bias of the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="phi_a_bias_onset[3]" valueReference="19" description="Onset time of the bias of the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="phi_p_drift[1]" valueReference="20" description="Drift rate of the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="phi_p_drift[2]" valueReference="21" description="Drift rate of the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="phi_p_drift[3]" valueReference="22" description="Drift rate of the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="phi_v_drift[1]" valueReference="23" description="Drift rate of the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s2" start="0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="phi_v_drift[2]" valueReference="24" description="Drift rate of the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="phi_v_drift[3]" valueReference="25" description="Drift rate of the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="phi_a_drift[1]" valueReference="26" description="Drift rate of the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/s" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="phi_a_drift[2]" valueReference="27" description="Drift rate of the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/s" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="phi_a_drift[3]" valueReference="28" description="Drift rate of the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic): rate*(t - onset) (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/s" start="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="phi_p_drift_onset[1]" valueReference="29" description="Onset time of the drift of the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="phi_p_drift_onset[2]" valueReference="30" description="Onset time of the drift of the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="phi_p_drift_onset[3]" valueReference="31" description="Onset time of the drift of the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="phi_v_drift_onset[1]" valueReference="32" description="Onset time of the drift of the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="phi_v_drift_onset[2]" valueReference="33" description="Onset time of the drift of the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="phi_v_drift_onset[3]" valueReference="34" description="Onset time of the drift of the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="phi_a_drift_onset[1]" valueReference="35" description="Onset time of the drift of the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="phi_a_drift_onset[2]" valueReference="36" description="Onset time of the drift of the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="phi_a_drift_onset[3]" valueReference="37" description="Onset time of the drift of the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="phi_p_noise[1]" valueReference="38" description="RMS of band-limited noise on the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="phi_p_noise[2]" valueReference="39" description="RMS of band-limited noise on the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="phi_p_noise[3]" valueReference="40" description="RMS of band-limited noise on the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="phi_v_noise[1]" valueReference="41" description="RMS of band-limited noise on the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="phi_v_noise[2]" valueReference="42" description="RMS of band-limited noise on the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="phi_v_noise[3]" valueReference="43" description="RMS of band-limited noise on the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="phi_a_noise[1]" valueReference="44" description="RMS of band-limited noise on the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="phi_a_noise[2]" valueReference="45" description="RMS of band-limited noise on the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="phi_a_noise[3]" valueReference="46" description="RMS of band-limited noise on the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic) (0: off; 64 sinusoids up to the cut-off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="phi_p_noise_cutoff[1]" valueReference="47" description="Cut-off frequency of the noise on the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="phi_p_noise_cutoff[2]" valueReference="48" description="Cut-off frequency of the noise on the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="phi_p_noise_cutoff[3]" valueReference="49" description="Cut-off frequency of the noise on the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="phi_v_noise_cutoff[1]" valueReference="50" description="Cut-off frequency of the noise on the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="phi_v_noise_cutoff[2]" valueReference="51" description="Cut-off frequency of the noise on the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="phi_v_noise_cutoff[3]" valueReference="52" description="Cut-off frequency of the noise on the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="phi_a_noise_cutoff[1]" valueReference="53" description="Cut-off frequency of the noise on the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="phi_a_noise_cutoff[2]" valueReference="54" description="Cut-off frequency of the noise on the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="phi_a_noise_cutoff[3]" valueReference="55" description="Cut-off frequency of the noise on the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="10"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="phi_p_noise_seed[1]" valueReference="56" description="Seed of the noise&apos;s phases on the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="phi_p_noise_seed[2]" valueReference="57" description="Seed of the noise&apos;s phases on the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="phi_p_noise_seed[3]" valueReference="58" description="Seed of the noise&apos;s phases on the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="phi_v_noise_seed[1]" valueReference="59" description="Seed of the noise&apos;s phases on the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="phi_v_noise_seed[2]" valueReference="60" description="Seed of the noise&apos;s phases on the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="phi_v_noise_seed[3]" valueReference="61" description="Seed of the noise&apos;s phases on the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="phi_a_noise_seed[1]" valueReference="62" description="Seed of the noise&apos;s phases on the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="phi_a_noise_seed[2]" valueReference="63" description="Seed of the noise&apos;s phases on the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="phi_a_noise_seed[3]" valueReference="64" description="Seed of the noise&apos;s phases on the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0" min="0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="phi_p_noise_onset[1]" valueReference="65" description="Onset time of the noise of the position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="phi_p_noise_onset[2]" valueReference="66" description="Onset time of the noise of the position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="phi_p_noise_onset[3]" valueReference="67" description="Onset time of the noise of the position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="phi_v_noise_onset[1]" valueReference="68" description="Onset time of the noise of the velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="phi_v_noise_onset[2]" valueReference="69" description="Onset time of the noise of the velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="phi_v_noise_onset[3]" valueReference="70" description="Onset time of the noise of the velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="phi_a_noise_onset[1]" valueReference="71" description="Onset time of the noise of the actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="phi_a_noise_onset[2]" valueReference="72" description="Onset time of the noise of the actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="phi_a_noise_onset[3]" valueReference="73" description="Onset time of the noise of the actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="phi_p[1]" valueReference="74" description="The position sensor fault phi_p[1] of joint 1 &apos;joint1&apos; (revolute): table (held) + bias + drift + noise; connect to the plant&apos;s phi_p[1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="phi_p[2]" valueReference="75" description="The position sensor fault phi_p[2] of joint 2 &apos;joint2&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_p[2]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="phi_p[3]" valueReference="76" description="The position sensor fault phi_p[3] of joint 3 &apos;joint3&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_p[3]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="phi_v[1]" valueReference="77" description="The velocity sensor fault phi_v[1] of joint 1 &apos;joint1&apos; (revolute): table (held) + bias + drift + noise; connect to the plant&apos;s phi_v[1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="phi_v[2]" valueReference="78" description="The velocity sensor fault phi_v[2] of joint 2 &apos;joint2&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_v[2]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="phi_v[3]" valueReference="79" description="The velocity sensor fault phi_v[3] of joint 3 &apos;joint3&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_v[3]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="phi_a[1]" valueReference="80" description="The actuator fault phi_a[1] of joint 1 &apos;joint1&apos; (revolute): table (held) + bias + drift + noise; connect to the plant&apos;s phi_a[1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="phi_a[2]" valueReference="81" description="The actuator fault phi_a[2] of joint 2 &apos;joint2&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_a[2]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="phi_a[3]" valueReference="82" description="The actuator fault phi_a[3] of joint 3 &apos;joint3&apos; (prismatic): table (held) + bias + drift + noise; connect to the plant&apos;s phi_a[3]" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="75" dependencies="3 12 21 30"/>
      <Unknown index="76" dependencies="4 13 22 31 40 49 58 67"/>
      <Unknown index="77" dependencies="41 50 59 68"/>
      <Unknown index="78" dependencies="6 15 24 33"/>
      <Unknown index="79" dependencies="25 34 43 52 61 70"/>
      <Unknown index="80" dependencies="8 17"/>
      <Unknown index="81" dependencies="9 18 27 36 45 54 63 72"/>
      <Unknown index="82" dependencies="46 55 64 73"/>
      <Unknown index="83" dependencies="11 20 29 38"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
