<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="faultpid fault-aware PID (gravity-compensated, driven by sensor readings)" guid="{ae1ba3f3-4716-df41-7a70-e5f262050adf}" description="Decentralised PID with gravity compensation for the 3-DOF cylindrical robot, computed from the (possibly faulty) sensor readings" version="0.1.0" generationTool="faultpid 0.1.0 (fmi2-layer)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="faultpid_pid" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="faultpid_pid" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.m/(rad.s)">
      <BaseUnit kg="1" m="2" s="-3" rad="-1"/>
    </Unit>
    <Unit name="N/(m.s)">
      <BaseUnit kg="1" s="-3"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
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
    <Unit name="rad.s">
      <BaseUnit s="1" rad="1"/>
    </Unit>
    <Unit name="m.s">
      <BaseUnit m="1" s="1"/>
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
    <ScalarVariable name="KP[1]" valueReference="1" description="Proportional gain of joint 1 &apos;joint1&apos; (revolute) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="120"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="KP[2]" valueReference="2" description="Proportional gain of joint 2 &apos;joint2&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="100"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="KP[3]" valueReference="3" description="Proportional gain of joint 3 &apos;joint3&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="50"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="KD[1]" valueReference="4" description="Derivative gain of joint 1 &apos;joint1&apos; (revolute) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" start="110"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="KD[2]" valueReference="5" description="Derivative gain of joint 2 &apos;joint2&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="50"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="KD[3]" valueReference="6" description="Derivative gain of joint 3 &apos;joint3&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="30"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="KI[1]" valueReference="7" description="Integral gain of joint 1 &apos;joint1&apos; (revolute) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/(rad.s)" start="50"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="KI[2]" valueReference="8" description="Integral gain of joint 2 &apos;joint2&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/(m.s)" start="50"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="KI[3]" valueReference="9" description="Integral gain of joint 3 &apos;joint3&apos; (prismatic) (diagonal entry)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/(m.s)" start="20"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="q_ref[1]" valueReference="10" description="Set-point of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="1.5707963267948966"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="q_ref[2]" valueReference="11" description="Set-point of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.2"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="q_ref[3]" valueReference="12" description="Set-point of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="m2" valueReference="13" description="Mass of link 2 (gravity compensation g(q) = [0, g*(m2 + m3), 0])" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="2.5"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="m3" valueReference="14" description="Mass of link 3 (gravity compensation)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="g" valueReference="15" description="Gravitational acceleration (gravity compensation)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="q_meas[1]" valueReference="16" description="Measured position of joint 1 &apos;joint1&apos; (revolute)" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="q_meas[2]" valueReference="17" description="Measured position of joint 2 &apos;joint2&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="q_meas[3]" valueReference="18" description="Measured position of joint 3 &apos;joint3&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="qdot_meas[1]" valueReference="19" description="Measured velocity of joint 1 &apos;joint1&apos; (revolute)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="qdot_meas[2]" valueReference="20" description="Measured velocity of joint 2 &apos;joint2&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="qdot_meas[3]" valueReference="21" description="Measured velocity of joint 3 &apos;joint3&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="u[1]" valueReference="22" description="Control torque of joint 1 &apos;joint1&apos; (revolute): -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="u[2]" valueReference="23" description="Control force of joint 2 &apos;joint2&apos; (prismatic): -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="u[3]" valueReference="24" description="Control force of joint 3 &apos;joint3&apos; (prismatic): -KP*(q_meas - q_ref) - KD*qdot_meas - KI*ups + g(q_meas)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="ups[1]" valueReference="25" description="Integral of the measured position error of joint 1 &apos;joint1&apos; (revolute); a state" causality="local" variability="continuous" initial="exact">
      <Real unit="rad.s" start="0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="ups[2]" valueReference="26" description="Integral of the measured position error of joint 2 &apos;joint2&apos; (prismatic); a state" causality="local" variability="continuous" initial="exact">
      <Real unit="m.s" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="ups[3]" valueReference="27" description="Integral of the measured position error of joint 3 &apos;joint3&apos; (prismatic); a state" causality="local" variability="continuous" initial="exact">
      <Real unit="m.s" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="der(ups[1])" valueReference="28" description="q_meas[1] - q_ref[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" derivative="26"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="der(ups[2])" valueReference="29" description="q_meas[2] - q_ref[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" derivative="27"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="der(ups[3])" valueReference="30" description="q_meas[3] - q_ref[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" derivative="28"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="23" dependencies="17 20 26"/>
      <Unknown index="24" dependencies="18 21 27"/>
      <Unknown index="25" dependencies="19 22 28"/>
    </Outputs>
    <Derivatives>
      <Unknown index="29" dependencies="17"/>
      <Unknown index="30" dependencies="18"/>
      <Unknown index="31" dependencies="19"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="23" dependencies="2 5 8 11 17 20 26"/>
      <Unknown index="24" dependencies="3 6 9 12 14 15 16 18 21 27"/>
      <Unknown index="25" dependencies="4 7 10 13 19 22 28"/>
      <Unknown index="29" dependencies="11 17"/>
      <Unknown index="30" dependencies="12 18"/>
      <Unknown index="31" dependencies="13 19"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
