<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorPlant"
  guid="{e0f4f62b-05c3-4154-08e0-d78c6041516f}"
  description="Quadrotor dynamics of eq. (1) of &apos;ESO based adaptive neural network control for a quadrotor against wind and payload disturbances&apos;, with the paper&apos;s wind and payload disturbances, a cable-suspended payload, Dryden wind with drag, rotor lag and saturation, and sensor noise."
  author="The quadrotor-fmu authors"
  version="0.4.0"
  copyright="Copyright (c) 2026 The quadrotor-fmu authors"
  license="MIT OR Apache-2.0 (either licence at your option; the texts are in documentation/licenses/)"
  generationTool="quadrotor-fmu 0.4.0 (Rust FMI 2.0 co-simulation layer)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="QuadrotorPlant"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s2/m2">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="PayloadModel" description="The payload disturbance d_q of eq. (1).">
      <Enumeration>
        <Item name="none" value="1" description="No payload disturbance"/>
        <Item name="paper_case1" value="2" description="Paper Case 1: d_q1 = -1.6 sin(0.1t) + 0.8 sin(0.44t), d_q2 = 1.5 sin(0.4t) + 1.5 cos(0.7t), d_q3 = cos(0.7t)"/>
        <Item name="paper_case2" value="3" description="Paper Case 2: d_q1 = -1.5 sin(0.2t) + 0.7 cos(0.6t), d_q2 = 2 sin(t), d_q3 = 2 cos(0.3t)"/>
        <Item name="pendulum" value="4" description="Point-mass payload on a tension-only spring-damper cable"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="WindModel" description="The wind disturbance d_w of eq. (1).">
      <Enumeration>
        <Item name="none" value="1" description="No wind"/>
        <Item name="paper_white_noise" value="2" description="Paper wind: uniform white noise with peak wind_amplitude, held over wind_hold_period"/>
        <Item name="dryden" value="3" description="Mean wind plus Dryden turbulence, acting through aerodynamic drag"/>
        <Item name="constant" value="4" description="Constant mean wind, acting through aerodynamic drag"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="RotorModel" description="The actuator model between requested and achieved u1..u4.">
      <Enumeration>
        <Item name="ideal" value="1" description="Achieved thrusts equal the requested ones"/>
        <Item name="first_order" value="2" description="Four rotors with first-order lag motor_time_constant and limits [rotor_thrust_min, rotor_thrust_max]"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Frame" description="Rotor layout: which rotor thrusts make u2 (roll) and u3 (pitch).">
      <Enumeration>
        <Item name="plus" value="1" description="Plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y, at distance l"/>
        <Item name="x" value="2" description="X: rotor 1 front-right (+x,-y), 2 rear-right (-x,-y), 3 rear-left (-x,+y), 4 front-left (+x,+y), at l/sqrt(2) from both axes"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notices from the model (limits and projections activating, initialization details)."/>
    <Category name="logStatusWarning" description="Messages of calls that return fmi2Warning."/>
    <Category name="logStatusDiscard" description="Messages of calls that return fmi2Discard."/>
    <Category name="logStatusError" description="Messages of calls that return fmi2Error (always with the values involved)."/>
    <Category name="logStatusFatal" description="Messages of calls that return fmi2Fatal."/>
    <Category name="logAll" description="All of the categories above."/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="m" valueReference="0" description="Quadrotor mass (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1e-6" start="1.2"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="g" valueReference="1" description="Gravitational acceleration, along -z (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="9.8"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="l" valueReference="2" description="Arm length: centre of mass to rotor axis (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-6" start="0.16"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="Ix" valueReference="3" description="Roll moment of inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.017"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="Iy" valueReference="4" description="Pitch moment of inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.017"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="Iz" valueReference="5" description="Yaw moment of inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.028"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="x0" valueReference="6" description="Initial position x, world frame (z up)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="y0" valueReference="7" description="Initial position y." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="z0" valueReference="8" description="Initial position z." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="vx0" valueReference="9" description="Initial velocity x." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="vy0" valueReference="10" description="Initial velocity y." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="vz0" valueReference="11" description="Initial velocity z." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="phi0" valueReference="12" description="Initial roll angle, |phi0| &lt; pi/2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="theta0" valueReference="13" description="Initial pitch angle, |theta0| &lt; pi/2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="psi0" valueReference="14" description="Initial yaw angle." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="phi_dot0" valueReference="15" description="Initial roll-angle rate (eq. 1 integrates Euler-angle rates)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="theta_dot0" valueReference="16" description="Initial pitch-angle rate." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="psi_dot0" valueReference="17" description="Initial yaw-angle rate." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="solver_step" valueReference="18" description="Internal fixed RK4 step on the absolute grid start + k*solver_step (1e-4 s: omega*h &lt;= 0.015 for the attitude loop and the cable mode; a 1 ms step is 10 substeps; at least 1e-6 s)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="0.1" start="0.0001"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="disturbance_onset" valueReference="19" description="Start of the paper&apos;s disturbance signals and of the payload pushes (paper: 20 s in Case 1, 25 s in Case 2)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="payload_mass" valueReference="20" description="Pendulum payload mass (the experiment&apos;s 200 g bottle)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1e-6" start="0.2"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="cable_length" valueReference="21" description="Unstretched cable length from the quadrotor&apos;s centre of mass." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" start="0.5"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="cable_stiffness" valueReference="22" description="Axial cable stiffness (tension only)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.001" start="4000.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="cable_damping" valueReference="23" description="Axial cable damping (about 2 % of the axial mode)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="payload_drag_coefficient" valueReference="24" description="Quadratic drag coefficient of the payload, with the dryden and constant winds." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" min="0.0" start="0.008"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="push_force" valueReference="25" description="Force of each random horizontal push." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="push_duration" valueReference="26" description="Duration of each push." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.2"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="push_window" valueReference="27" description="Pushes start uniformly in [disturbance_onset, disturbance_onset + push_window]." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="30.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="wind_amplitude" valueReference="28" description="Peak of the paper&apos;s white-noise wind (uniform in +-amplitude), an acceleration; with disturbance_as_force = true the paper&apos;s signals are read as forces, and this is then a force in N divided by m. The applied wind is the output wind_acc_x/y/z (m/s2)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="5.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="wind_hold_period" valueReference="29" description="Hold period of the paper&apos;s white-noise wind (0.1 s: Simulink&apos;s Band-Limited White Noise default sample time; the paper does not say)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" start="0.1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="wind_mean_x" valueReference="30" description="Mean wind velocity x (the experiment&apos;s 4 m/s fan), for dryden and constant." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="4.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="wind_mean_y" valueReference="31" description="Mean wind velocity y." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="wind_mean_z" valueReference="32" description="Mean wind velocity z." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="turbulence_sigma" valueReference="33" description="Dryden turbulence intensity per axis." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" start="0.4"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="turbulence_length" valueReference="34" description="Dryden scale length (correlation time L/V)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-6" start="1.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="turbulence_period" valueReference="35" description="Sample period of the Dryden process on the absolute grid." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-7" start="0.001"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="drag_linear" valueReference="36" description="Linear aerodynamic drag coefficient." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0.0" start="0.25"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="drag_quadratic" valueReference="37" description="Quadratic aerodynamic drag coefficient 0.5*rho*Cd*A." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" min="0.0" start="0.03"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="rotor_yaw_coefficient" valueReference="38" description="Yaw reaction-torque coefficient: u4 = k(f1 - f2 + f3 - f4)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.016"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="motor_time_constant" valueReference="39" description="First-order rotor time constant while the thrust rises (f_cmd &gt;= f); also while it falls when motor_time_constant_down is 0." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" start="0.02"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="rotor_thrust_min" valueReference="40" description="Minimum thrust of one rotor." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="rotor_thrust_max" valueReference="41" description="Maximum thrust of one rotor." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="8.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="position_noise_std" valueReference="42" description="Position measurement noise standard deviation." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.002"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="attitude_noise_std" valueReference="43" description="Attitude measurement noise standard deviation." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" start="0.002"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="rate_noise_std" valueReference="44" description="Rate measurement noise standard deviation." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.01"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="noise_period" valueReference="45" description="Measurement noise sample period on the absolute grid." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-7" start="0.001"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="u1" valueReference="46" description="Total thrust, along the body z axis." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="u2" valueReference="47" description="Roll input; enters as (l/Ix)*u2 (eq. 1; a force, erratum 12)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="u3" valueReference="48" description="Pitch input; enters as (l/Iy)*u3 (eq. 1; a force)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="u4" valueReference="49" description="Yaw torque; enters as u4/Iz (eq. 1)." causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="d_ext_x" valueReference="50" description="Extra disturbance acceleration x, for any signal an importer injects." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="d_ext_y" valueReference="51" description="Extra disturbance acceleration y." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="d_ext_z" valueReference="52" description="Extra disturbance acceleration z." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="x" valueReference="53" description="Measured position x (with measurement noise when on)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="y" valueReference="54" description="Measured position y." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="z" valueReference="55" description="Measured position z." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="vx" valueReference="56" description="Velocity x (true)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="vy" valueReference="57" description="Velocity y (true)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="vz" valueReference="58" description="Velocity z (true)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="phi" valueReference="59" description="Measured roll angle." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="theta" valueReference="60" description="Measured pitch angle." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="psi" valueReference="61" description="Measured yaw angle." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="phi_dot" valueReference="62" description="Measured roll-angle rate." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="theta_dot" valueReference="63" description="Measured pitch-angle rate." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="psi_dot" valueReference="64" description="Measured yaw-angle rate." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="x_true" valueReference="65" description="True position x (no noise)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="y_true" valueReference="66" description="True position y." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="z_true" valueReference="67" description="True position z." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="d_x" valueReference="68" description="True total disturbance acceleration x: everything beyond eq. 1&apos;s thrust and gravity (what an observer should estimate)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="d_y" valueReference="69" description="True total disturbance acceleration y." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="d_z" valueReference="70" description="True total disturbance acceleration z." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="payload_x" valueReference="71" description="Payload position x (the quadrotor&apos;s position without a pendulum)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="payload_y" valueReference="72" description="Payload position y." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="payload_z" valueReference="73" description="Payload position z." causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="cable_tension" valueReference="74" description="Cable tension (0 when slack or without a pendulum)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="u1_actual" valueReference="75" description="Achieved total thrust (after rotor lag and limits)." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="u2_actual" valueReference="76" description="Achieved roll input." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="u3_actual" valueReference="77" description="Achieved pitch input." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="u4_actual" valueReference="78" description="Achieved yaw torque." causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="wind_x" valueReference="79" description="Wind velocity x, world frame (wind_model = dryden, constant; it acts through drag); 0 for none and paper_white_noise (whose wind is the acceleration wind_acc_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="wind_y" valueReference="80" description="Wind velocity y (as wind_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="wind_z" valueReference="81" description="Wind velocity z, up (as wind_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="rotor_efficiency_1" valueReference="82" description="Thrust efficiency of rotor 1 (plus: +x; x: front-right): its thrust is this times its motor&apos;s lagged thrust (limits bound the motor command). first_order rotors only; ignored by ideal rotors." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.5" start="1.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="rotor_efficiency_2" valueReference="83" description="Thrust efficiency of rotor 2 (plus: -y; x: rear-right), as rotor_efficiency_1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.5" start="1.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="rotor_efficiency_3" valueReference="84" description="Thrust efficiency of rotor 3 (plus: -x; x: rear-left), as rotor_efficiency_1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.5" start="1.0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="rotor_efficiency_4" valueReference="85" description="Thrust efficiency of rotor 4 (plus: +y; x: front-left), as rotor_efficiency_1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.5" start="1.0"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="fault_efficiency" valueReference="86" description="Factor on the failing rotor&apos;s efficiency from fault_onset on (0.7: 30 % thrust loss)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.7"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="fault_onset" valueReference="87" description="Time of the rotor fault: it switches at the first solver grid point at or after this time." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="rotor_thrust_1" valueReference="88" description="Thrust of rotor 1 (plus: +x; x: front-right): achieved (efficiency times lagged motor thrust) with first_order rotors; the unmixed request (no limits) with ideal rotors." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="rotor_thrust_2" valueReference="89" description="Thrust of rotor 2 (plus: -y; x: rear-right), as rotor_thrust_1." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="rotor_thrust_3" valueReference="90" description="Thrust of rotor 3 (plus: -x; x: rear-left), as rotor_thrust_1." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="rotor_thrust_4" valueReference="91" description="Thrust of rotor 4 (plus: +y; x: front-left), as rotor_thrust_1." causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="rotors_at_limit" valueReference="92" description="Number of rotors (0-4) whose unmixed thrust request (the held u1..u4) is at or beyond [rotor_thrust_min, rotor_thrust_max]: clamped there by first_order rotors; with ideal rotors the rotors real limits would clip." causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="wind_acc_x" valueReference="100" description="White-noise wind acceleration x as applied (wind_model = paper_white_noise: uniform in +-wind_amplitude, held wind_hold_period, divided by m with disturbance_as_force); 0 for the other wind models. Part of d_x." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="wind_acc_y" valueReference="101" description="White-noise wind acceleration y (as wind_acc_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="wind_acc_z" valueReference="102" description="White-noise wind acceleration z (as wind_acc_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="motor_time_constant_down" valueReference="103" description="First-order rotor time constant while the thrust falls (f_cmd &lt; f); 0 (default): the same as motor_time_constant." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="acc_x" valueReference="104" description="Accelerometer: specific force along body x, R^T (a + g e_z) with the true attitude, plus accel_bias_x and (with measurement_noise) noise of accel_noise_std; reads (0, 0, g) at rest." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="acc_y" valueReference="105" description="Accelerometer: specific force along body y (as acc_x)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="acc_z" valueReference="106" description="Accelerometer: specific force along body z (as acc_x; +g at rest and level)." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="accel_noise_std" valueReference="107" description="Accelerometer noise standard deviation per body axis (with measurement_noise; sampled every noise_period)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="0.03"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="accel_bias_x" valueReference="108" description="Accelerometer bias along body x, added to acc_x (with or without measurement_noise)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="accel_bias_y" valueReference="109" description="Accelerometer bias along body y (as accel_bias_x)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="accel_bias_z" valueReference="110" description="Accelerometer bias along body z (as accel_bias_x)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="seed" valueReference="0" description="Seed of every random process (each process and axis has its own stream)." causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="push_count" valueReference="1" description="Number of random pushes on the payload (the experiment&apos;s manual adjustments)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="10000" start="0"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="payload_model" valueReference="2" description="Payload disturbance model." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="PayloadModel" start="1"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="wind_model" valueReference="3" description="Wind disturbance model." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="WindModel" start="1"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="rotor_model" valueReference="4" description="Actuator model." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="RotorModel" start="1"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="fault_rotor" valueReference="5" description="Rotor that fails: 0 = none (default), 1..4. From fault_onset on its efficiency is multiplied by fault_efficiency. first_order rotors only." causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="4" start="0"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="frame" valueReference="6" description="Rotor layout (plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y; x: the plus layout turned by -45 deg about z, rotor 1 front-right, 2 rear-right, 3 rear-left, 4 front-left). Maps rotor thrusts to u1..u4 for first_order rotors, and names the rotors of rotor_thrust_1..4 and rotors_at_limit." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Frame" start="1"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="disturbance_as_force" valueReference="0" description="Erratum 2: false (default) reads the paper&apos;s disturbance signals as accelerations (m/s2, the unit the paper gives); true reads them as forces divided by m, as eq. 1 writes." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="measurement_noise" valueReference="1" description="Adds seeded Gaussian noise to the measured position, attitude and rate outputs." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies=""/>
      <Unknown index="100" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
