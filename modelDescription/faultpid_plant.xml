<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="faultpid robot plant (3-DOF cylindrical manipulator with fault channels)" guid="{053fbd5e-bba9-0856-953b-83e5d71ea114}" description="3-DOF cylindrical robot (rotary, vertical prismatic, horizontal prismatic) of Milic, Kasac, Lukas (Sensors 2023) with position/velocity sensor and actuator fault channels" version="0.1.0" generationTool="faultpid 0.1.0 (fmi2-layer)" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="faultpid_plant" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="faultpid_plant" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
    </Unit>
    <Unit name="m/rad">
      <BaseUnit m="1" rad="-1"/>
    </Unit>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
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
    <ScalarVariable name="L2" valueReference="1" description="Length of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.5"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="L3" valueReference="2" description="Length of link 3" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="LA" valueReference="3" description="Length of the vertical column carrying link 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.4"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="m2" valueReference="4" description="Mass of link 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="2.5"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="m3" valueReference="5" description="Mass of link 3" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="I1" valueReference="6" description="Moment of inertia of link 1 about the vertical axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="g" valueReference="7" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="Fp[1,1]" valueReference="8" description="Entry (1,1) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="Fp[1,2]" valueReference="9" description="Entry (1,2) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="Fp[1,3]" valueReference="10" description="Entry (1,3) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="Fp[2,1]" valueReference="11" description="Entry (2,1) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/rad" start="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="Fp[2,2]" valueReference="12" description="Entry (2,2) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="Fp[2,3]" valueReference="13" description="Entry (2,3) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="Fp[3,1]" valueReference="14" description="Entry (3,1) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/rad" start="0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="Fp[3,2]" valueReference="15" description="Entry (3,2) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="Fp[3,3]" valueReference="16" description="Entry (3,3) of the position sensor fault channel: q_meas = q + Fp*phi_p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="Fv[1,1]" valueReference="17" description="Entry (1,1) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="Fv[1,2]" valueReference="18" description="Entry (1,2) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="Fv[1,3]" valueReference="19" description="Entry (1,3) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="Fv[2,1]" valueReference="20" description="Entry (2,1) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/rad" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="Fv[2,2]" valueReference="21" description="Entry (2,2) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="Fv[2,3]" valueReference="22" description="Entry (2,3) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="Fv[3,1]" valueReference="23" description="Entry (3,1) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/rad" start="0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="Fv[3,2]" valueReference="24" description="Entry (3,2) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="Fv[3,3]" valueReference="25" description="Entry (3,3) of the velocity sensor fault channel: qdot_meas = qdot + Fv*phi_v" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="Fa[1,1]" valueReference="26" description="Entry (1,1) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="Fa[1,2]" valueReference="27" description="Entry (1,2) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="Fa[1,3]" valueReference="28" description="Entry (1,3) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="Fa[2,1]" valueReference="29" description="Entry (2,1) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" start="0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="Fa[2,2]" valueReference="30" description="Entry (2,2) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="Fa[2,3]" valueReference="31" description="Entry (2,3) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="Fa[3,1]" valueReference="32" description="Entry (3,1) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" start="0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="Fa[3,2]" valueReference="33" description="Entry (3,2) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="Fa[3,3]" valueReference="34" description="Entry (3,3) of the actuator fault channel: applied force = u + Fa*phi_a" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="q0[1]" valueReference="35" description="Initial position of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="q0[2]" valueReference="36" description="Initial position of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="q0[3]" valueReference="37" description="Initial position of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="qdot0[1]" valueReference="38" description="Initial velocity of joint 1 &apos;joint1&apos; (revolute)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="qdot0[2]" valueReference="39" description="Initial velocity of joint 2 &apos;joint2&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="qdot0[3]" valueReference="40" description="Initial velocity of joint 3 &apos;joint3&apos; (prismatic)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="h" valueReference="41" description="Internal co-simulation step of the integrator selected by the parameter integrator; any communication step works" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="integrator" valueReference="42" description="Co-simulation integrator: 1 = AB4 with RK4 start-up (default), 2 = classical RK4 with the inputs held over each step (one-step: exactly the sampled-data loop a co-simulation master forms)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="u[1]" valueReference="43" description="Commanded torque on joint 1 &apos;joint1&apos; (revolute)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="u[2]" valueReference="44" description="Commanded force on joint 2 &apos;joint2&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="u[3]" valueReference="45" description="Commanded force on joint 3 &apos;joint3&apos; (prismatic)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="phi_p[1]" valueReference="46" description="Fault signal 1 of the position sensor channel" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="phi_p[2]" valueReference="47" description="Fault signal 2 of the position sensor channel" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="phi_p[3]" valueReference="48" description="Fault signal 3 of the position sensor channel" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="phi_v[1]" valueReference="49" description="Fault signal 1 of the velocity sensor channel" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="phi_v[2]" valueReference="50" description="Fault signal 2 of the velocity sensor channel" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="phi_v[3]" valueReference="51" description="Fault signal 3 of the velocity sensor channel" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="phi_a[1]" valueReference="52" description="Fault signal 1 of the actuator channel" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="phi_a[2]" valueReference="53" description="Fault signal 2 of the actuator channel" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="phi_a[3]" valueReference="54" description="Fault signal 3 of the actuator channel" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="q[1]" valueReference="55" description="True position of joint 1 &apos;joint1&apos; (revolute); a state, starting at q0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="q[2]" valueReference="56" description="True position of joint 2 &apos;joint2&apos; (prismatic); a state, starting at q0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="q[3]" valueReference="57" description="True position of joint 3 &apos;joint3&apos; (prismatic); a state, starting at q0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="qdot[1]" valueReference="58" description="True velocity of joint 1 &apos;joint1&apos; (revolute); a state, starting at qdot0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="qdot[2]" valueReference="59" description="True velocity of joint 2 &apos;joint2&apos; (prismatic); a state, starting at qdot0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="qdot[3]" valueReference="60" description="True velocity of joint 3 &apos;joint3&apos; (prismatic); a state, starting at qdot0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="q_meas[1]" valueReference="61" description="Position sensor reading of joint 1 &apos;joint1&apos; (revolute): q + Fp*phi_p" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="q_meas[2]" valueReference="62" description="Position sensor reading of joint 2 &apos;joint2&apos; (prismatic): q + Fp*phi_p" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="q_meas[3]" valueReference="63" description="Position sensor reading of joint 3 &apos;joint3&apos; (prismatic): q + Fp*phi_p" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="qdot_meas[1]" valueReference="64" description="Velocity sensor reading of joint 1 &apos;joint1&apos; (revolute): qdot + Fv*phi_v" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="qdot_meas[2]" valueReference="65" description="Velocity sensor reading of joint 2 &apos;joint2&apos; (prismatic): qdot + Fv*phi_v" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="qdot_meas[3]" valueReference="66" description="Velocity sensor reading of joint 3 &apos;joint3&apos; (prismatic): qdot + Fv*phi_v" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="der(q[1])" valueReference="67" description="Derivative of q[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="56"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="der(q[2])" valueReference="68" description="Derivative of q[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="57"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="der(q[3])" valueReference="69" description="Derivative of q[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="58"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="der(qdot[1])" valueReference="70" description="Acceleration of joint 1 &apos;joint1&apos; (revolute)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="59"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="der(qdot[2])" valueReference="71" description="Acceleration of joint 2 &apos;joint2&apos; (prismatic)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="60"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="der(qdot[3])" valueReference="72" description="Acceleration of joint 3 &apos;joint3&apos; (prismatic)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="61"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="56" dependencies="56"/>
      <Unknown index="57" dependencies="57"/>
      <Unknown index="58" dependencies="58"/>
      <Unknown index="59" dependencies="59"/>
      <Unknown index="60" dependencies="60"/>
      <Unknown index="61" dependencies="61"/>
      <Unknown index="62" dependencies="47 48 49 56"/>
      <Unknown index="63" dependencies="47 48 49 57"/>
      <Unknown index="64" dependencies="47 48 49 58"/>
      <Unknown index="65" dependencies="50 51 52 59"/>
      <Unknown index="66" dependencies="50 51 52 60"/>
      <Unknown index="67" dependencies="50 51 52 61"/>
    </Outputs>
    <Derivatives>
      <Unknown index="68" dependencies="59"/>
      <Unknown index="69" dependencies="60"/>
      <Unknown index="70" dependencies="61"/>
      <Unknown index="71" dependencies="44 53 54 55 58 59 61"/>
      <Unknown index="72" dependencies="45 53 54 55"/>
      <Unknown index="73" dependencies="46 53 54 55 58 59"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="56" dependencies="36"/>
      <Unknown index="57" dependencies="37"/>
      <Unknown index="58" dependencies="38"/>
      <Unknown index="59" dependencies="39"/>
      <Unknown index="60" dependencies="40"/>
      <Unknown index="61" dependencies="41"/>
      <Unknown index="62" dependencies="9 10 11 36 47 48 49"/>
      <Unknown index="63" dependencies="12 13 14 37 47 48 49"/>
      <Unknown index="64" dependencies="15 16 17 38 47 48 49"/>
      <Unknown index="65" dependencies="18 19 20 39 50 51 52"/>
      <Unknown index="66" dependencies="21 22 23 40 50 51 52"/>
      <Unknown index="67" dependencies="24 25 26 41 50 51 52"/>
      <Unknown index="68" dependencies="39"/>
      <Unknown index="69" dependencies="40"/>
      <Unknown index="70" dependencies="41"/>
      <Unknown index="71" dependencies="2 3 4 5 6 7 27 28 29 38 39 41 44 53 54 55"/>
      <Unknown index="72" dependencies="5 6 8 30 31 32 45 53 54 55"/>
      <Unknown index="73" dependencies="2 3 6 33 34 35 38 39 46 53 54 55"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
