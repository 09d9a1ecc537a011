<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorController"
  guid="{631f2343-a349-7e69-c9bc-081dcf9def98}"
  description="Quadrotor position controller of &apos;ESO based adaptive neural network control for a quadrotor against wind and payload disturbances&apos; (ESO + adaptive RBF network, eqs. 4-22) and comparison controllers, the position law chosen by algorithm: eso_rbf, ladrc, smc, mftsmc, adfoc, pid, geometric, l1, indi, each a law of its own; the paper&apos;s feedback-linearising attitude loop or a cascaded angle -&gt; rate loop with a prioritised rotor mixer (inner_loop); the paper&apos;s reference trajectories or an external reference."
  author="The quadrotor-fmu authors"
  version="0.4.0"
  copyright="Copyright (c) 2026 The quadrotor-fmu authors"
  license="MIT OR Apache-2.0 (either licence at your option; the texts are in documentation/licenses/)"
  generationTool="quadrotor-fmu 0.4.0 (Rust FMI 2.0 co-simulation layer)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="QuadrotorController"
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
    <Unit name="1/kg">
      <BaseUnit kg="-1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.kg">
      <BaseUnit kg="2" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Algorithm" description="The position-control law.">
      <Enumeration>
        <Item name="eso_rbf" value="1" description="The paper&apos;s ESO + adaptive RBF-network controller, eqs. (4)-(22)."/>
        <Item name="ladrc" value="2" description="Linear ADRC, Gao&apos;s bandwidth form: the same ESO with a fixed input gain."/>
        <Item name="smc" value="3" description="Classical sliding mode with a boundary layer, no disturbance estimate."/>
        <Item name="mftsmc" value="4" description="Model-free nonsingular terminal sliding mode with a time-delay estimate."/>
        <Item name="adfoc" value="5" description="Adaptive fractional-order sliding mode with backstepping (Gruenwald-Letnikov)."/>
        <Item name="pid" value="6" description="PID with derivative on the measurement and back-calculation anti-windup (Astrom &amp; Hagglund)."/>
        <Item name="geometric" value="7" description="Geometric tracking control on SE(3), position part (Lee, Leok &amp; McClamroch 2010)."/>
        <Item name="l1" value="8" description="L1 adaptive augmentation of the geometric controller: state predictor, piecewise-constant adaptation, low-pass filter (Wu et al., L1Quad, 2023)."/>
        <Item name="indi" value="9" description="Incremental nonlinear dynamic inversion of the translational dynamics from the measured acceleration and thrust (Smeur et al. 2018, Tal &amp; Karaman 2021)."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Trajectory" description="The reference the controller follows.">
      <Enumeration>
        <Item name="external" value="1" description="The reference inputs x_ref ... psi_ref, through reference_filter (default third_order: positions only, velocity and acceleration derived)."/>
        <Item name="case1" value="2" description="Paper Case 1, eq. (35): x = 5 sin(t/3), y = -5 sin(t/3) cos(t/3), z = 0.7 t."/>
        <Item name="case2" value="3" description="Paper Case 2 helix: x = 5 sin(t/3), y = 5 cos(t/3), z = 0.8 t."/>
        <Item name="hover" value="4" description="The flight experiment: hover at [0, 0, 1] m."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Adaptation" description="Discretisation of the weight update (22).">
      <Enumeration>
        <Item name="explicit" value="1" description="The paper&apos;s: control with the current weights, then a forward-Euler update (a ~30 Hz limit cycle in z at gamma = 1000)."/>
        <Item name="semi_implicit" value="2" description="Update the weights first, then control with the new weights."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="InnerLoop" description="The attitude loop and rotor allocation behind the position law.">
      <Enumeration>
        <Item name="paper_pd" value="1" description="Feedback-linearising PD on the angles (att_omega, att_zeta), u2..u4 unlimited by the rotors (the paper&apos;s configuration)."/>
        <Item name="cascaded" value="2" description="Cascaded angle -&gt; rate loop (PX4, Brescianini 2013) designed for the rotor lag, prioritised desaturating mixer into the rotor envelope."/>
        <Item name="geometric" value="4" description="The cascaded loop with the attitude error and the desired body rates of Lee, Leok and McClamroch&apos;s geometric control on SO(3) instead of Euler-angle differences; same rate loop and mixer."/>
        <Item name="indi" value="3" description="INDI (Smeur et al. 2016): the angle loop of cascaded, then moment increments from the measured angular acceleration and the rotors&apos; present moments, same mixer; no integrator."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="AdaptiveLaw" description="The weight update of the ESO-RBF law (eq. 22 or a robust version).">
      <Enumeration>
        <Item name="paper" value="1" description="Eq. (22) with the projection of G-hat onto [g_hat_min, g_hat_max] (errata item 9)."/>
        <Item name="e_modification" value="2" description="Eq. (22) plus the leakage -gamma*nu*|s|*(W - W0) (Narendra &amp; Annaswamy 1987), backward Euler."/>
        <Item name="normalized" value="3" description="Eq. (22) divided by m^2 = 1 + |h|^2 u^2 / u_ref^2 (Ioannou &amp; Sun 1996, ch. 8)."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="FractionalMethod" description="Evaluation of the Gruenwald-Letnikov sums.">
      <Enumeration>
        <Item name="exact" value="1" description="The exact GL sums over the whole memory (cost linear in adfoc_memory_length)."/>
        <Item name="sum_of_exponentials" value="2" description="Sum-of-exponentials compression of the GL weights (cost logarithmic in adfoc_memory_length; relative weight error below 1e-4)."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ReferenceFilter" description="How the external reference inputs become the reference (trajectory = external only).">
      <Enumeration>
        <Item name="none" value="1" description="The inputs x_ref..az_ref as given (connect the velocities and accelerations, or they are taken as 0)."/>
        <Item name="third_order" value="2" description="Positions x_ref, y_ref, z_ref through a type-3 tracking loop (poles at -reference_filter_bandwidth) that derives velocity and acceleration; vx_ref..az_ref are ignored."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Frame" description="Rotor layout: which rotor thrusts make u2 (roll) and u3 (pitch).">
      <Enumeration>
        <Item name="plus" value="1" description="Plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y, at distance l"/>
        <Item name="x" value="2" description="X: rotor 1 front-right (+x,-y), 2 rear-right (-x,-y), 3 rear-left (-x,+y), 4 front-left (+x,+y), at l/sqrt(2) from both axes"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TiltHeading" description="The heading at which the desired roll and pitch are solved from the force demand.">
      <Enumeration>
        <Item name="desired" value="1" description="At the desired yaw psi_d (the paper&apos;s configuration)."/>
        <Item name="measured" value="2" description="At the measured yaw psi, so a yaw error (a rotor fault, saturated rotors) does not turn the thrust away from the demand."/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ActuatorFeedback" description="Where the rotors&apos; present thrust comes from, for the laws that use the actuator state (indi).">
      <Enumeration>
        <Item name="model" value="1" description="The controller&apos;s first-order model of the rotors it commanded (time constant motor_time_constant): needs no input."/>
        <Item name="telemetry" value="2" description="The sum of the inputs rotor_thrust_1..4 (ESC telemetry, N)."/>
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
    <ScalarVariable name="sample_period" valueReference="0" description="Controller sample period, 1e-5 to 0.1 s (at least 1e-5 s: each communication step costs one sample per period)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-5" max="0.1" start="0.001"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="m" valueReference="1" description="Nominal mass (Table 1): the nominal gain 1/m of every law and the hover trim." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1e-6" start="1.2"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="g" valueReference="2" description="Nominal gravitational acceleration (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" start="9.8"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="l" valueReference="3" description="Nominal arm length (Table 1), for the attitude loop." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-9" start="0.16"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="Ix" valueReference="4" description="Nominal roll inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.017"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="Iy" valueReference="5" description="Nominal pitch inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.017"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="Iz" valueReference="6" description="Nominal yaw inertia (Table 1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="1e-9" start="0.028"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="max_tilt" valueReference="7" description="Tilt limit of the commanded thrust vector, below 1.5 rad. 0 (default): derived from the thrust-to-weight ratio, the largest tilt at which the rotors still hold altitude with 25 % thrust to spare, at most pi/4 (45 degrees, PX4&apos;s MPC_TILTMAX_AIR); a vehicle whose derived limit would be below 15 degrees is refused." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" max="1.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="u1_min" valueReference="8" description="Minimum total thrust." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="u1_max" valueReference="9" description="Maximum total thrust. 0 (default): derived, 4 x rotor_thrust_max (what the four rotors give)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="fz_min" valueReference="10" description="Minimum vertical thrust component kept by the tilt limit. 0 (default): derived, 0.1 m g." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="att_omega" valueReference="11" description="Attitude-loop bandwidth: kp = omega^2, kd = 2 zeta omega." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="20.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="att_zeta" valueReference="12" description="Attitude-loop damping ratio (1: critical)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="10.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="u2_max" valueReference="13" description="Limit on |u2| (1000 N: effectively none)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="1000.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="u3_max" valueReference="14" description="Limit on |u3| (1000 N: effectively none)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="1000.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="u4_max" valueReference="15" description="Limit on |u4| (1000 N m: effectively none)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0.0" start="1000.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="cmd_filter_omega" valueReference="16" description="Natural frequency of the attitude command filters (desired rates come from them)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="40.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="cmd_filter_zeta" valueReference="17" description="Damping ratio of the attitude command filters." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="10.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="omega_o" valueReference="18" description="eso_rbf: ESO bandwidth; beta = 3w, 3w^2, w^3 (the paper&apos;s 20: 60, 1200, 8000)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="17.117559511383437"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="eso_rbf" low="5.0" high="80.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="kp" valueReference="19" description="eso_rbf: position gain kp of eq. (21)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="5.727610440470225"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="eso_rbf" low="0.5" high="40.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="kd" valueReference="20" description="eso_rbf: velocity gain kd of eq. (21)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="6.011848644094179"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="eso_rbf" low="1.0" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="gamma" valueReference="21" description="eso_rbf: adaptation gain of eq. (22) (0 freezes the weights). Declared dimensionless: eq. (22) is not dimensionally homogeneous (its Xi solves eq. 29 with the identity, mixing m and m/s), so gamma is the paper&apos;s number applied to SI values." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000000000.0" start="0.156923686305338"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="eso_rbf" low="0.1" high="10000.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="rbf_center_span" valueReference="22" description="eso_rbf: RBF centres evenly on [-span, span], the same on both inputs (1: the paper&apos;s c = -1, -0.5, 0, 0.5, 1). Declared dimensionless: it applies to q in m and to q-dot in m/s alike, as in the paper." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="rbf_width" valueReference="23" description="eso_rbf: Gaussian width b of eq. (20). Declared dimensionless: it applies to q in m and to q-dot in m/s alike, as in the paper." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="3.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="g_hat_min" valueReference="24" description="eso_rbf: lower bound of the projection of G-hat. 0 (default): derived, 0.5/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/kg" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="g_hat_max" valueReference="25" description="eso_rbf: upper bound of the projection of G-hat. 0 (default): derived, 2/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/kg" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="weight_norm_max" valueReference="26" description="eso_rbf: cap on the norm of the network weights." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/kg" min="0.0" start="100.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="ladrc_omega_o" valueReference="27" description="ladrc: ESO bandwidth." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="16.9302685903736"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="ladrc" low="5.0" high="80.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="ladrc_omega_c" valueReference="28" description="ladrc: controller bandwidth (the paper&apos;s configuration: sqrt(5), the same kp = 5 as the paper&apos;s law)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="2.9564064721206664"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="ladrc" low="0.5" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="ladrc_kp" valueReference="29" description="ladrc: position gain with ladrc_use_paper_gains." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="5.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="ladrc_kd" valueReference="30" description="ladrc: velocity gain with ladrc_use_paper_gains." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="8.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="smc_lambda" valueReference="31" description="smc: sliding-surface slope." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="5.837529441429814"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="smc" low="0.3" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="smc_k" valueReference="32" description="smc: linear reaching gain." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="2.95281555822558"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="smc" low="0.3" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="smc_eta" valueReference="33" description="smc: switching gain (above the largest expected disturbance)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" max="10000.0" start="8.313316083448946"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="smc" low="0.1" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="smc_phi" valueReference="34" description="smc: boundary-layer thickness." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" max="10000.0" start="3.6992609415226525"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="smc" low="0.01" high="5.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="smc_observer_omega" valueReference="35" description="smc: bandwidth of the velocity observer." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="39.586006775063865"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="smc" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="mftsmc_alpha_ratio" valueReference="36" description="mftsmc: alpha of the ultra-local model as a multiple of 1/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="mftsmc_filter_omega" valueReference="37" description="mftsmc: low-pass cut-off of the time-delay estimate of F." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="2.533521828841754"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="mftsmc" low="2.0" high="60.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="mftsmc_beta" valueReference="38" description="mftsmc: terminal-surface gain beta of s = e + |e-dot|^r sgn(e-dot)/beta. Its SI unit, (m/s)^r/m with r = mftsmc_p/mftsmc_q, depends on those parameters and has no fixed FMI unit: declared dimensionless, applied to SI values." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="10000.0" start="1.137270679756365"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="mftsmc" low="0.2" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="mftsmc_p" valueReference="39" description="mftsmc: exponent numerator p (1 &lt; p/q &lt; 2)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="5.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="mftsmc_q" valueReference="40" description="mftsmc: exponent denominator q." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="3.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="mftsmc_k" valueReference="41" description="mftsmc: reaching gain." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" max="10000.0" start="4.528631161711829"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="mftsmc" low="0.3" high="30.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="mftsmc_phi" valueReference="42" description="mftsmc: boundary layer on s." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="10000.0" start="0.23354112720943654"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="mftsmc" low="0.01" high="5.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="mftsmc_observer_omega" valueReference="43" description="mftsmc: bandwidth of the velocity observer." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="45.357124370423755"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="mftsmc" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="adfoc_c1" valueReference="44" description="adfoc: backstepping gain on e1." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="1.7980295193440974"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.3" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="adfoc_c2" valueReference="45" description="adfoc: backstepping gain on e2." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="7.596044367266323"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.3" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="adfoc_lambda" valueReference="46" description="adfoc: weight of the fractional integral in the surface s = e2 + lambda D^(a-1) e2. Its SI unit, s^(a-1) with a = adfoc_order, depends on that parameter and has no fixed FMI unit: declared dimensionless, applied to SI values." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1000.0" start="0.10089635260642703"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.1" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="adfoc_order" valueReference="47" description="adfoc: fractional order a in (0, 1); the surface uses D^(a-1)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.8"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="adfoc_gamma" valueReference="48" description="adfoc: adaptation rate gamma of the switching gain, d(rho)/dt = gamma (|s| - sigma rho)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="1000000.0" start="0.7542260203614817"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.1" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="adfoc_sigma" valueReference="49" description="adfoc: sigma-modification of the adaptive gain." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1000.0" start="0.07914579460108966"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.01" high="10.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="adfoc_epsilon" valueReference="50" description="adfoc: width of the smooth switching function tanh(s/epsilon)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" max="1000.0" start="0.14259031028791058"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="0.01" high="2.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="adfoc_rho0" valueReference="51" description="adfoc: initial switching gain." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="adfoc_observer_omega" valueReference="52" description="adfoc: bandwidth of the velocity observer." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="36.209486944215556"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="adfoc" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="x" valueReference="53" description="Measured position x, world frame (z up)." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="y" valueReference="54" description="Measured position y." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="z" valueReference="55" description="Measured position z." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="phi" valueReference="56" description="Measured roll angle." causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="theta" valueReference="57" description="Measured pitch angle." causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="psi" valueReference="58" description="Measured yaw angle." causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="phi_dot" valueReference="59" description="Measured roll-angle rate." causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="theta_dot" valueReference="60" description="Measured pitch-angle rate." causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="psi_dot" valueReference="61" description="Measured yaw-angle rate." causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="x_ref" valueReference="62" description="Reference position x, world frame (z up); used with trajectory = external (ignored, and logged once, otherwise)." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="y_ref" valueReference="63" description="Reference position y (as x_ref)." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="z_ref" valueReference="64" description="Reference position z, up (as x_ref)." causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="vx_ref" valueReference="65" description="Reference velocity x: used with trajectory = external and reference_filter = none; ignored (and logged once) with third_order, which derives it from x_ref." causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="vy_ref" valueReference="66" description="Reference velocity y (as vx_ref)." causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="vz_ref" valueReference="67" description="Reference velocity z (as vx_ref)." causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="ax_ref" valueReference="68" description="Reference acceleration x (feed-forward): used with trajectory = external and reference_filter = none; ignored (and logged once) with third_order, which derives it from x_ref." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="ay_ref" valueReference="69" description="Reference acceleration y (as ax_ref)." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="az_ref" valueReference="70" description="Reference acceleration z (as ax_ref)." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="psi_ref" valueReference="71" description="Reference yaw angle; used with trajectory = external (never filtered: the attitude command filter smooths it)." causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="u1" valueReference="72" description="Total thrust." causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="u2" valueReference="73" description="Roll input (a force entering as l/Ix u2, erratum 12)." causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="u3" valueReference="74" description="Pitch input (a force entering as l/Iy u3)." causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="u4" valueReference="75" description="Yaw torque." causality="output" variability="discrete" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="phi_d" valueReference="76" description="Desired roll angle (command-filtered)." causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="theta_d" valueReference="77" description="Desired pitch angle (command-filtered)." causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="psi_d" valueReference="78" description="Desired yaw angle (command-filtered)." causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="x_hat" valueReference="79" description="Estimated position x (ESO Z1, or the law&apos;s observer)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="y_hat" valueReference="80" description="Estimated position y." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="z_hat" valueReference="81" description="Estimated position z." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="vx_hat" valueReference="82" description="Estimated velocity x (ESO Z2)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="vy_hat" valueReference="83" description="Estimated velocity y." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="vz_hat" valueReference="84" description="Estimated velocity z." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="d_hat_x" valueReference="85" description="Estimated lumped disturbance x (ESO Z3), comparable with the plant&apos;s d_x." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="d_hat_y" valueReference="86" description="Estimated lumped disturbance y." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="d_hat_z" valueReference="87" description="Estimated lumped disturbance z, gravity excluded (Z3 + g)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="g_hat_x" valueReference="88" description="Network estimate G-hat of the input gain, x (eq. 19)." causality="output" variability="discrete" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="g_hat_y" valueReference="89" description="G-hat, y." causality="output" variability="discrete" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="g_hat_z" valueReference="90" description="G-hat, z." causality="output" variability="discrete" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="weight_norm" valueReference="91" description="Norm of the RBF network weights of the three axes together (eso_rbf; 0 for the other laws)." causality="output" variability="discrete" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="e_x" valueReference="92" description="Tracking error x_d - x." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="e_y" valueReference="93" description="Tracking error y_d - y." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="e_z" valueReference="94" description="Tracking error z_d - z." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="x_d" valueReference="95" description="Reference position x in use." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="y_d" valueReference="96" description="Reference position y in use." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="z_d" valueReference="97" description="Reference position z in use." causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="pid_kp" valueReference="98" description="pid: proportional gain Kp ((s^2 + 8 s + 5)(s + 0.25) = s^3 + Kd s^2 + Kp s + Ki)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="30.78511912374429"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="pid" low="0.5" high="40.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="pid_integral_time" valueReference="99" description="pid: integral time Ti; the integral gain is Ki = pid_kp/Ti." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000.0" start="1.5592690587465015"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="pid" low="0.3" high="30.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="pid_kd" valueReference="100" description="pid: derivative gain Kd (on the measured velocity; the reference enters through its own velocity)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="8.163395076679185"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="pid" low="1.0" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="pid_tracking_time" valueReference="101" description="pid: anti-windup back-calculation time constant T_t. 0 (default): derived, sqrt(Ti Td) with Td = pid_kd/pid_kp (Astrom&apos;s rule)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="pid_integral_limit" valueReference="102" description="pid: bound on the magnitude of the integral term." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" max="10000.0" start="8.0"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="pid_observer_omega" valueReference="103" description="pid: bandwidth of the velocity observer (the derivative filter)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="42.21731382133863"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="pid" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="rotor_thrust_min" valueReference="120" description="Minimum thrust of one rotor (inner_loop = cascaded; the plant&apos;s default)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="rotor_thrust_max" valueReference="121" description="Maximum thrust of one rotor (inner_loop = cascaded; the plant&apos;s default)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" start="8.0"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="rotor_yaw_coefficient" valueReference="122" description="Rotor yaw-torque coefficient: u4 = k (f1 - f2 + f3 - f4) (the plant&apos;s default)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-9" start="0.016"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="motor_time_constant" valueReference="123" description="Rotor time constant the rate loop compensates (inner_loop = cascaded; the plant&apos;s default)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" max="1.0" start="0.02"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="rate_crossover" valueReference="124" description="Rate-loop crossover frequency (inner_loop = cascaded). 0 (default): derived from the motor lag and the sample period, min(0.6/motor_time_constant, 0.06/sample_period) (30 rad/s for 20 ms rotors at 1 kHz)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="rate_integral_omega" valueReference="125" description="Rate-loop integral corner: K_i = K_r omega_i (inner_loop = cascaded). 0 (default): derived, rate_crossover/10; rate_integral_max = 0 switches the integrator off." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="angle_gain" valueReference="126" description="Angle-loop gain: rate set-point per angle error (inner_loop = cascaded). 0 (default): derived, rate_crossover/4." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="1000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="max_tilt_rate" valueReference="127" description="Limit of the roll and pitch rate set-points (inner_loop = cascaded)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="100.0" start="4.0"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="rate_integral_max" valueReference="128" description="Bound of the rate integrator&apos;s angular-acceleration output (inner_loop = cascaded)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s2" min="0.0" start="20.0"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="e_modification_nu" valueReference="160" description="eso_rbf: e-modification leakage weight nu: W&apos; = -gamma*(s*u*h + nu*|s|*(W - W0)) (adaptive_law = e_modification)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.kg" min="0.0" max="1000000000.0" start="100.0"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="normalization_force" valueReference="161" description="eso_rbf: reference force u_ref of the normalised gradient, m^2 = 1 + |h|^2 u^2/u_ref^2 (adaptive_law = normalized)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0.0" max="1000000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="weight_projection_radius" valueReference="162" description="eso_rbf: radius M of the ball |W - W0| &lt;= M of the weight projection (weight_projection = true); |G-hat - W0&apos;h| &lt;= M |h|." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/kg" min="0.0" max="1000.0" start="0.25"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="reference_filter_bandwidth" valueReference="180" description="reference_filter = third_order: the tracking loop&apos;s three poles at -bandwidth. Constant-acceleration motion is followed without steady lag; otherwise the derived acceleration is off by about 3*jerk/bandwidth and the velocity by 3*jerk/bandwidth^2 (a lemniscate with a 1.5 rad/s component of 1 m: 0.34 m/s2 and 11 mm/s at 30 rad/s). A position step overshoots by 21 %, with peak velocity 0.80*bandwidth and acceleration 0.23*bandwidth^2 per metre of step: shape steps and waypoints before the FMU, or use reference_filter = none." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="30.0"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="a_cmd_x" valueReference="181" description="Commanded acceleration x of the position law, world frame: u1*b3(phi_d, theta_d, psi_d)/m - g*e_z with the allocation&apos;s thrust and unfiltered desired angles (after the tilt and thrust limits), gravity excluded (0 at hover); drives a point-mass plant x&apos;&apos; = a_cmd." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="a_cmd_y" valueReference="182" description="Commanded acceleration y (as a_cmd_x)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="a_cmd_z" valueReference="183" description="Commanded acceleration z, up, gravity excluded (as a_cmd_x: 0 at hover)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="switching_gain_norm" valueReference="184" description="Norm of the adaptive switching gains rho-hat of the three axes together (adfoc; 0 for the other laws)." causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="trajectory_speed" valueReference="185" description="trajectory = case1 or case2 (no effect on hover, which is constant, or external): flies the built-in trajectory s = trajectory_speed times as fast, reference position p0(s*t), velocity s*p0&apos;(s*t), acceleration s^2*p0&apos;&apos;(s*t), with p0 the trajectory as listed (s = 1, the default: the paper&apos;s). case2 at 0.6 is the helix at 0.2 rad/s climbing at 0.48 m/s. 0.001 to 10." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="max_tilt_in_use" valueReference="186" description="The tilt limit in use: max_tilt, or its derived value when max_tilt = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="u1_max_in_use" valueReference="187" description="The total-thrust limit in use: u1_max, or 4 x rotor_thrust_max when u1_max = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="fz_min_in_use" valueReference="188" description="The minimum vertical force in use: fz_min, or 0.1 m g when fz_min = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="rate_crossover_in_use" valueReference="189" description="The rate-loop crossover in use: rate_crossover, or its derived value when rate_crossover = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="angle_gain_in_use" valueReference="190" description="The angle-loop gain in use: angle_gain, or rate_crossover/4 when angle_gain = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1/s"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="rate_integral_omega_in_use" valueReference="191" description="The rate-loop integral corner in use: rate_integral_omega, or rate_crossover/10 when rate_integral_omega = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="g_hat_min_in_use" valueReference="192" description="eso_rbf&apos;s lower bound of G-hat in use: g_hat_min, or 0.5/m when g_hat_min = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="g_hat_max_in_use" valueReference="193" description="eso_rbf&apos;s upper bound of G-hat in use: g_hat_max, or 2/m when g_hat_max = 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1/kg"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="position_time_scale" valueReference="194" description="Time scale s of the position laws, 0 &lt; s &lt;= 1: every law runs s times slower than its gains say (its linear poles, crossover and filters times s, its linear margins unchanged), to keep it below a slow attitude loop. 1 (default): as tuned. 0: derived, min(1, rate_crossover/30 rad/s) with inner_loop = cascaded -- 30 rad/s is the attitude loop the committed gains were tuned behind (20 ms rotors) -- and 1 with inner_loop = paper_pd. The laws&apos; nonlinear terms with absolute units (MFTSMC&apos;s rate clamp, eso_rbf&apos;s RBF centres and normalisation force) are not scaled, so a scaled law is not its own flight slowed down: see the documentation before using it." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="position_time_scale_in_use" valueReference="195" description="The position laws&apos; time scale in use: position_time_scale, or min(1, rate_crossover_in_use/30 rad/s) when it is 0 (inner_loop = cascaded; 1 with paper_pd)." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="pid_tracking_time_in_use" valueReference="196" description="pid&apos;s anti-windup time constant in use: pid_tracking_time, or sqrt(Ti Td) of pid&apos;s gains when it is 0." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="acc_x" valueReference="197" description="Accelerometer: specific force along body x (read by algorithm = indi only; the others ignore it)." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="acc_y" valueReference="198" description="Accelerometer: specific force along body y (as acc_x)." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="acc_z" valueReference="199" description="Accelerometer: specific force along body z, +g at rest and level (as acc_x)." causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="rotor_thrust_1" valueReference="200" description="Thrust of rotor 1 as ESC telemetry reports it (read only with actuator_feedback = telemetry, by the laws that use the actuator state: indi)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="rotor_thrust_2" valueReference="201" description="Thrust of rotor 2 (as rotor_thrust_1)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="rotor_thrust_3" valueReference="202" description="Thrust of rotor 3 (as rotor_thrust_1)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="rotor_thrust_4" valueReference="203" description="Thrust of rotor 4 (as rotor_thrust_1)." causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="geometric_kx" valueReference="204" description="geometric: position gain k_x/m of Lee et al. 2010 (per unit of nominal mass)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="5.0"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="geometric" low="0.5" high="40.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="geometric_kv" valueReference="205" description="geometric: velocity gain k_v/m (per unit of nominal mass; on the observer&apos;s velocity)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="8.0"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="geometric" low="1.0" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="geometric_observer_omega" valueReference="206" description="geometric: bandwidth of the velocity observer." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="40.0"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="geometric" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="l1_kx" valueReference="207" description="l1: baseline (geometric) position gain k_x/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="5.886371809180597"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="l1" low="0.5" high="40.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="l1_kv" valueReference="208" description="l1: baseline (geometric) velocity gain k_v/m." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="5.822601874391448"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="l1" low="1.0" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="l1_observer_omega" valueReference="209" description="l1: bandwidth of the velocity observer whose velocity the state predictor follows." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="33.77279755310483"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="l1" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="l1_predictor_pole" valueReference="210" description="l1: -A_s, the pole of the state predictor dv_hat/dt = b0 u - g + sigma_hat + A_s (v_hat - v); below 0.5/sample_period." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="8.648161646017284"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="l1" low="1.0" high="200.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="l1_filter_omega" valueReference="211" description="l1: bandwidth of the low-pass filter C(s) = w/(s + w) on the adaptive input: the uncertainty below it is cancelled." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="5.309109715650979"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="l1" low="0.5" high="60.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="l1_sigma_max" valueReference="212" description="l1: bound on the magnitude of the uncertainty estimate sigma_hat (the projection of the adaptation law)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.0" max="10000.0" start="20.0"/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="indi_kp" valueReference="213" description="indi: position gain k_p of the wanted acceleration." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="0.0" max="10000.0" start="3.990127255340326"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="indi" low="0.5" high="40.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="indi_kd" valueReference="214" description="indi: velocity gain k_d of the wanted acceleration." causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" max="10000.0" start="7.4084635562288845"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="indi" low="1.0" high="20.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="indi_filter_omega" valueReference="215" description="indi: natural frequency of the second-order Butterworth filter applied alike to the measured acceleration and the measured thrust." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="7.176841071898584"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="indi" low="2.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="indi_observer_omega" valueReference="216" description="indi: bandwidth of the velocity observer (fed with the measured acceleration)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="19.432765705595667"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="indi" low="5.0" high="100.0" log="true"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="indi_attitude_filter_omega" valueReference="217" description="inner_loop = indi: natural frequency of the second-order Butterworth filter applied alike to the differentiated measured rates and to the rotors&apos; moments (Smeur et al. 2016)." causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" max="10000.0" start="50.0"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="algorithm" valueReference="0" description="The position-control law." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Algorithm" start="1"/>
      <Annotations>
        <Tool name="quadsim">
          <ItemGroups>
            <ItemGroup item="eso_rbf" group="paper"/>
            <ItemGroup item="ladrc" group="baseline"/>
            <ItemGroup item="smc" group="baseline"/>
            <ItemGroup item="mftsmc" group="baseline"/>
            <ItemGroup item="adfoc" group="baseline"/>
            <ItemGroup item="pid" group="baseline"/>
            <ItemGroup item="geometric" group="state_of_the_art"/>
            <ItemGroup item="l1" group="state_of_the_art"/>
            <ItemGroup item="indi" group="state_of_the_art"/>
          </ItemGroups>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="trajectory" valueReference="1" description="The reference: a built-in trajectory of the paper (case1, case2, hover), or external (the inputs x_ref ... psi_ref, through reference_filter)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Trajectory" start="2"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="adaptation" valueReference="2" description="eso_rbf: discretisation of the weight update (22); semi_implicit by default; erratum 10 gives the reason and the measured figures." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Adaptation" start="2"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="rbf_nodes" valueReference="3" description="eso_rbf: number of Gaussian nodes (eq. 20)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="64" start="5"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="mftsmc_filter_order" valueReference="4" description="mftsmc: order of the low-pass filter on the estimate of F (1 or 2)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="2" start="2"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="adfoc_memory_length" valueReference="5" description="adfoc: Gruenwald-Letnikov memory in samples (5000 = 5 s at 1 kHz)." causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="600000" start="5000"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="inner_loop" valueReference="10" description="The attitude loop and rotor allocation: cascaded (default: angle -&gt; rate loop designed for the rotor lag, prioritised mixer into the rotor envelope) or paper_pd (the paper&apos;s feedback-linearising PD, u2..u4 unlimited by the rotors)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="InnerLoop" start="2"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="adaptive_law" valueReference="20" description="eso_rbf: weight update: paper (eq. 22), e_modification (Narendra &amp; Annaswamy 1987) or normalized (Ioannou &amp; Sun 1996, ch. 8)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="AdaptiveLaw" start="3"/>
      <Annotations>
        <Tool name="quadsim">
          <Tuning group="eso_rbf" choices="paper e_modification normalized"/>
        </Tool>
      </Annotations>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="adfoc_fractional_method" valueReference="30" description="adfoc: evaluation of the Gruenwald-Letnikov sums: sum_of_exponentials (default; cost logarithmic in the memory, RMSE within 1e-9 of exact) or exact (linear in the memory)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="FractionalMethod" start="2"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="reference_filter" valueReference="40" description="trajectory = external only (no effect on case1, case2, hover): third_order (default) takes the positions x_ref, y_ref, z_ref and derives velocity and acceleration with a type-3 tracking loop, ignoring vx_ref..az_ref; none uses x_ref..az_ref as given." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ReferenceFilter" start="2"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="frame" valueReference="41" description="Rotor layout the mixer allocates into (inner_loop = cascaded): plus (rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y) or x (plus turned by -45 deg about z: 1 front-right, 2 rear-right, 3 rear-left, 4 front-left); must be the plant&apos;s frame." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Frame" start="1"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="tilt_heading" valueReference="42" description="The heading at which the desired roll and pitch are solved from the force demand: measured (default: the measured yaw, so the thrust points where the position law asks while the yaw is off) or desired (the paper&apos;s: psi_d)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="TiltHeading" start="2"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="actuator_feedback" valueReference="43" description="Where the rotors&apos; present thrust comes from, for the laws that use the actuator state (algorithm = indi; the others ignore it): model (default: the controller&apos;s first-order model of its commanded rotors, time constant motor_time_constant with inner_loop = cascaded, the command itself with paper_pd) or telemetry (the sum of the inputs rotor_thrust_1..4)." causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ActuatorFeedback" start="1"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="start_at_reference_velocity" valueReference="0" description="eso_rbf: start the ESO velocity at the reference velocity (false: from rest, as the paper)." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="ladrc_use_paper_gains" valueReference="1" description="ladrc: use ladrc_kp, ladrc_kd instead of omega_c^2, 2 omega_c." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="ladrc_start_at_reference_velocity" valueReference="2" description="ladrc: start the ESO velocity at the reference velocity." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="adfoc_steady_history" valueReference="3" description="adfoc: fill the fractional memory with the initial error at reset." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="airmode" valueReference="10" description="Airmode: at low thrust the collective rises so roll/pitch are kept; off: only lowered at high thrust, roll/pitch scaled at low thrust (inner_loop = cascaded)." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="weight_projection" valueReference="20" description="eso_rbf: project the weights onto the ball |W - W0| &lt;= weight_projection_radius after every update (Ioannou &amp; Sun 1996), with any adaptive_law." causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="118" dependencies=""/>
      <Unknown index="119" dependencies=""/>
      <Unknown index="120" dependencies=""/>
      <Unknown index="121" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
