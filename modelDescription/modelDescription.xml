<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WheelSoil" guid="{f624b3c0-772c-18f0-f34d-0f7cffcb50bd}" description="Rigid wheel in soil with forward and side slip: six-axis wheel force and sinkage from a DEM soil bed or the Bekker/Janosi model" version="0.1.0" generationTool="wheelsoil 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="WheelSoil" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="kPa" factor="0.001"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit rad="1" s="-1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N/m(n+1)">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N/m(n+2)">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="Pa/m">
      <BaseUnit kg="1" m="-2" s="-2"/>
    </Unit>
    <Unit name="Pa/m2">
      <BaseUnit kg="1" m="-3" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m"/>
    </SimpleType>
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="Energy">
      <Real quantity="Energy" unit="J"/>
    </SimpleType>
    <SimpleType name="Pressure">
      <Real quantity="Pressure" unit="Pa"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad" displayUnit="deg"/>
    </SimpleType>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
    </SimpleType>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="Dimensionless">
      <Real quantity="Dimensionless" unit="1"/>
    </SimpleType>
    <SimpleType name="BekkerKc">
      <Real quantity="BekkerCohesiveModulus" unit="N/m(n+1)"/>
    </SimpleType>
    <SimpleType name="BekkerKphi">
      <Real quantity="BekkerFrictionalModulus" unit="N/m(n+2)"/>
    </SimpleType>
    <SimpleType name="BekkerReload">
      <Real quantity="ReloadingModulus" unit="Pa/m"/>
    </SimpleType>
    <SimpleType name="BekkerReloadSlope">
      <Real quantity="ReloadingModulusSlope" unit="Pa/m2"/>
    </SimpleType>
    <SimpleType name="SoilModel">
      <Enumeration>
        <Item name="bekker_janosi" value="1" description="Analytical Bekker/Janosi model with side slip (paper eqs. 19-27)"/>
        <Item name="dem" value="2" description="Discrete element soil bed with a faceted rigid wheel"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="DriveMode">
      <Enumeration>
        <Item name="prescribed" value="1" description="v_travel and omega are inputs (prescribed slip)"/>
        <Item name="towed" value="2" description="v_travel is an input, omega is free (no driving torque)"/>
        <Item name="self_propelled" value="3" description="omega is an input, v_travel is free (no drawbar load)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="BekkerSource">
      <Enumeration>
        <Item name="material_preset" value="1" description="Table 4 preset of the chosen material"/>
        <Item name="parameters" value="2" description="the bekker.* parameter values"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="VerticalMode">
      <Enumeration>
        <Item name="load" value="1" description="the wheel carries wheel.load; its height is free"/>
        <Item name="position" value="2" description="the wheel centre height z is an input"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Fidelity">
      <Enumeration>
        <Item name="custom" value="1" description="the dem.* knobs as set (defaults: the small default scene)"/>
        <Item name="preview" value="2" description="20 mm spheres, 1.2 x 0.48 x 0.15 m bed, zone 2 r, step 0.3 of Rayleigh"/>
        <Item name="standard" value="3" description="15 mm spheres, 2 x 0.48 x 0.3 m bed, zone 2.5 r, step 0.2 of Rayleigh"/>
        <Item name="paper" value="4" description="the paper&apos;s bed: 9.5 mm spheres, 3.015 x 0.48 x 0.6 m, zone 2.5 r, step 0.2 of Rayleigh"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Kinematics">
      <Enumeration>
        <Item name="slip" value="1" description="v_travel, omega, slip_angle and z drive the wheel along ground x"/>
        <Item name="wheel_state" value="2" description="the wheel state (wheel_state.pos, .rot, .lin_vel, .ang_vel; world frame) drives the wheel along any path in the ground plane; outputs wheel_load.force and .moment"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="SoilPatch">
      <Enumeration>
        <Item name="bin" value="1" description="the fixed soil bin with walls (dem.bed_length x dem.bed_width, world frame): the run stops at its end"/>
        <Item name="moving" value="2" description="square tiles of settled soil (side dem.bed_width) laid around the wheels and dropped behind them: no limit on distance, any direction (README, Moving soil patch)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: bad input, illegal calls, failed steps"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logEvents" description="Initialization, mode changes, progress of long runs"/>
    <Category name="logDebug" description="Debug detail of the FMI layer and the model"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="soil_model" valueReference="1" description="Soil model: 1 bekker_janosi, 2 dem" causality="parameter" variability="fixed">
      <Enumeration declaredType="SoilModel" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="material" valueReference="2" description="Material: 1311 or 1111 (paper Tables 2 and 4; the DEM makes their calibrated particle, that of presets 1311-cal and 1111-cal), 1311-lit or 1111-lit (the same coefficients, the particle of the dem.clump_* knobs), another calibrated preset, or path/to/file.txt#name of a material file (README, Which particle)" causality="parameter" variability="fixed">
      <String start="1311"/>
    </ScalarVariable>
    <ScalarVariable name="wheel.diameter" valueReference="3" description="Wheel diameter D (paper Table 1)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.001" start="0.5349"/>
    </ScalarVariable>
    <ScalarVariable name="wheel.width" valueReference="4" description="Wheel width b (paper Table 1)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.001" start="0.1699"/>
    </ScalarVariable>
    <ScalarVariable name="wheel.load" valueReference="5" description="Vertical load carried by the wheel in vertical_mode = load" causality="parameter" variability="fixed">
      <Real declaredType="Force" min="0.1" max="10000.0" start="980.33"/>
    </ScalarVariable>
    <ScalarVariable name="drive_mode" valueReference="6" description="Drive mode: 1 prescribed, 2 towed, 3 self_propelled" causality="parameter" variability="fixed">
      <Enumeration declaredType="DriveMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="vertical_mode" valueReference="7" description="Vertical mode: 1 load (z free under wheel.load), 2 position (z is an input)" causality="parameter" variability="fixed">
      <Enumeration declaredType="VerticalMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="output.filter_window" valueReference="8" description="Moving-average window for the force and moment outputs; 0 = no filter" causality="parameter" variability="fixed">
      <Real declaredType="Time" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheels" valueReference="10" description="Number of wheels on the one soil (1-4): wheel k is driven by wheel[k].wheel_state.* and reports wheel[k].wheel_load.*; wheel[1].* are aliases of the unprefixed wheel_state.*/wheel_load.*; more than 1 needs kinematics = wheel_state" causality="parameter" variability="fixed">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="kinematics" valueReference="9" description="Kinematic interface: 1 slip (v_travel, omega, slip_angle, z), 2 wheel_state (the wheel&apos;s position, orientation and velocities in the world frame; needs vertical_mode = position and drive_mode = prescribed)" causality="parameter" variability="fixed">
      <Enumeration declaredType="Kinematics" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.source" valueReference="19" description="Where the bekker.* parameters come from: 1 material_preset (Table 4 of the chosen material; bekker.* values are ignored), 2 parameters (the bekker.* values as set)" causality="parameter" variability="fixed">
      <Enumeration declaredType="BekkerSource" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.kc" valueReference="20" description="Cohesive modulus kc [N/m^(n+1)]" causality="parameter" variability="fixed">
      <Real declaredType="BekkerKc" min="0.0" start="1.4"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.kphi" valueReference="21" description="Friction modulus kphi [N/m^(n+2)] (Table 4 prints kN)" causality="parameter" variability="fixed">
      <Real declaredType="BekkerKphi" min="0.0" start="9920000.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.n" valueReference="22" description="Bekker exponent n" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.001" start="1.48"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.c" valueReference="23" description="Soil cohesion c (the paper omits it; default 0 for dry sand)" causality="parameter" variability="fixed">
      <Real declaredType="Pressure" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.phi" valueReference="24" description="Internal friction angle phi (the paper omits it; default 34 deg, GEMM&apos;s angle of repose)" causality="parameter" variability="fixed">
      <Real declaredType="Angle" min="0.0" max="1.5707" start="0.5934119456780721"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.kx" valueReference="25" description="Longitudinal shear modulus Kx" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="1e-9" start="0.164"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.ky" valueReference="26" description="Lateral shear modulus Ky" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="1e-9" start="0.00124"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.d" valueReference="27" description="Bulldozing load scale D (eq. 22)" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" start="0.703"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.e" valueReference="28" description="Bulldozing slip scale E (eq. 22)" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.mu_rr" valueReference="29" description="Running resistance coefficient mu_rr (eq. 26)" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" start="0.207"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.alpha" valueReference="30" description="Slip exponent alpha of the contact area (eq. 21)" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" start="0.684"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.rut_cell" valueReference="600" description="Cell size of the rut memory of the ground (kinematics = wheel_state): a square grid in world x/y; 0 = wheel.width/10" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.rut_k0" valueReference="601" description="Unloading/reloading modulus of pre-compacted soil, k_u = rut_k0 + rut_au*z_max (Wong): its constant part [Pa/m]" causality="parameter" variability="fixed">
      <Real declaredType="BekkerReload" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.rut_au" valueReference="602" description="Unloading/reloading modulus k_u = rut_k0 + rut_au*z_max: its growth with the largest sinkage z_max so far [Pa/m^2]; k_u must exceed the virgin law&apos;s slope" causality="parameter" variability="fixed">
      <Real declaredType="BekkerReloadSlope" min="0.0" start="500000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="bekker.rut_keep" valueReference="603" description="How long a rut is remembered: a cell is forgotten once the wheel that marked it last has travelled this much further; 0 = for ever (the memory then grows with the distance)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0" start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.dt_fraction" valueReference="40" description="DEM time step as a fraction of the Rayleigh time step" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0001" max="1.0" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="dem.threads" valueReference="41" description="Worker threads for the DEM (0 = all cores; more than the cores are clamped to the cores, with a log line); results do not depend on it" causality="parameter" variability="fixed">
      <Integer min="0" max="1024" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.seed" valueReference="42" description="Seed of the particle factory" causality="parameter" variability="fixed">
      <Integer min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dem.particle_radius" valueReference="43" description="Radius of the spheres of a particle (paper: 9.5 mm; default 15 mm: the small default scene)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0001" start="0.015"/>
    </ScalarVariable>
    <ScalarVariable name="dem.clump_spheres" valueReference="44" description="Spheres per multi-sphere particle (1-4)" causality="parameter" variability="fixed">
      <Integer min="1" max="4" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="dem.clump_distance" valueReference="45" description="Centre distance of neighbouring spheres in a particle, in sphere radii" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" max="2.0" start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="dem.bed_length" valueReference="46" description="Soil bin length along x (paper: 3.015 m)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.01" start="1.2"/>
    </ScalarVariable>
    <ScalarVariable name="dem.bed_width" valueReference="47" description="Soil bin width along y (paper: 0.48 m)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.01" start="0.48"/>
    </ScalarVariable>
    <ScalarVariable name="dem.bed_depth" valueReference="48" description="Soil depth (paper: 0.60 m)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.01" start="0.12"/>
    </ScalarVariable>
    <ScalarVariable name="dem.active_zone" valueReference="49" description="Half-size (along x and y) of the active soil zone around the wheel, in wheel radii; 0 = the whole bed is active" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" start="2.5"/>
    </ScalarVariable>
    <ScalarVariable name="dem.fidelity" valueReference="71" description="DEM fidelity preset: 1 custom (the dem.* knobs as set), 2 preview, 3 standard, 4 paper; a preset sets particle size, bed, active zone and step, and a knob set as well wins (README, Fidelity presets)" causality="parameter" variability="fixed">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dem.active_depth" valueReference="70" description="Depth of the active soil below the undisturbed surface, in wheel radii (deeper soil stays frozen, a rough rigid floor); 0 = the full depth is active" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.active_behind" valueReference="123" description="How far the active zone reaches behind the wheel centre (against its travel along x), in wheel radii; 0 = as far as dem.active_zone" causality="parameter" variability="fixed">
      <Real declaredType="Dimensionless" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.bed_cache" valueReference="50" description="Folder of the bed cache; empty = the FMU&apos;s resources or the system cache folder" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="dem.stress_csv" valueReference="51" description="CSV file for stress profiles along the contact patch; empty = none" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="dem.stress_interval" valueReference="52" description="Interval of stress-profile output" causality="parameter" variability="fixed">
      <Real declaredType="Time" min="1e-6" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dem.velocity_csv" valueReference="90" description="CSV file for the particle velocity field at and under the rim (paper figures 7 and 9): bins in the wheel&apos;s mid-plane, wheel-centred, velocities in the ground frame; empty = none" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="dem.velocity_interval" valueReference="91" description="Interval of velocity-field output (each record averages the samples, one per communication step, since the last)" causality="parameter" variability="fixed">
      <Real declaredType="Time" min="1e-6" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dem.velocity_bin" valueReference="92" description="Edge of the square bins of the velocity field in the wheel&apos;s mid-plane; 0 = one sphere diameter (2 dem.particle_radius)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.patch" valueReference="93" description="Where the DEM soil lies: 1 bin (the fixed bin with walls), 2 moving (soil tiles of side dem.bed_width that travel with the wheels; README, Moving soil patch)" causality="parameter" variability="fixed">
      <Enumeration declaredType="SoilPatch" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dem.patch_size" valueReference="94" description="dem.patch = moving: half-size of the square of live soil around each wheel centre (every tile reaching into it is simulated; a ring of frozen tiles borders the live ones)" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.01" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="dem.track_length" valueReference="95" description="dem.patch = moving: length of each wheel&apos;s recent path along which the soil (and its rut) is kept, so following wheels meet it" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0" start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.settle_time" valueReference="53" description="Time the wheel settles under its load before the velocities ramp up" causality="parameter" variability="fixed">
      <Real declaredType="Time" min="0.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dem.ramp_time" valueReference="54" description="Time over which v_travel and omega ramp from 0 to their inputs" causality="parameter" variability="fixed">
      <Real declaredType="Time" min="0.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dem.bed_blocks" valueReference="55" description="Blocks the bed is made of (one settled under periodic boundaries, replicated along x; paper: 5)" causality="parameter" variability="fixed">
      <Integer min="1" max="1000" start="4"/>
    </ScalarVariable>
    <ScalarVariable name="dem.wheel_x0" valueReference="56" description="Start position of the wheel centre along the bin; 0 = auto: min(0.5 m, bed length / 3), at least r + 5 cm" causality="parameter" variability="fixed">
      <Real declaredType="Length" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="dem.wheel_facets" valueReference="57" description="Rim facets of the wheel mesh (72: chord sag 0.25 mm on the paper&apos;s wheel)" causality="parameter" variability="fixed">
      <Integer min="8" max="100000" start="72"/>
    </ScalarVariable>
    <ScalarVariable name="dem.max_particles" valueReference="58" description="Budget of the bed: a scene whose bed takes more particles to make (counted before anything is allocated; the factory inserts up to 2x what the trimmed bed keeps) is refused; also refused when its memory (about 6 kB a particle) exceeds 80 % of the memory available" causality="parameter" variability="fixed">
      <Integer min="1" start="200000"/>
    </ScalarVariable>
    <ScalarVariable name="v_travel" valueReference="100" description="Travel speed of the carriage along ground x (input except in self_propelled)" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="101" description="Wheel spin rate about the wheel y axis, positive rolling forward (input except in towed)" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="slip_angle" valueReference="102" description="Side-slip angle beta: yaw of the wheel heading from the travel direction, positive to the left (|beta| &lt;= 89 deg)" causality="input" variability="continuous">
      <Real declaredType="Angle" min="-1.5533430342749532" max="1.5533430342749532" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="103" description="Wheel centre height above the undisturbed soil surface (vertical_mode = position)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.pos.x" valueReference="110" description="Wheel centre x, world frame (kinematics = wheel_state)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.pos.y" valueReference="111" description="Wheel centre y, world frame (kinematics = wheel_state)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.pos.z" valueReference="112" description="Wheel centre z above the undisturbed soil surface, world frame (kinematics = wheel_state)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.rot.e0" valueReference="113" description="Unit quaternion wheel body frame -&gt; world, scalar part (body x forward, y the spin axis to the left, z up)" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.rot.e1" valueReference="114" description="Unit quaternion wheel body frame -&gt; world, x part" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.rot.e2" valueReference="115" description="Unit quaternion wheel body frame -&gt; world, y part" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.rot.e3" valueReference="116" description="Unit quaternion wheel body frame -&gt; world, z part" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.lin_vel.x" valueReference="117" description="Velocity of the wheel centre, world x" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.lin_vel.y" valueReference="118" description="Velocity of the wheel centre, world y" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.lin_vel.z" valueReference="119" description="Velocity of the wheel centre, world z" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.ang_vel.x" valueReference="120" description="Angular velocity of the wheel body, world x" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.ang_vel.y" valueReference="121" description="Angular velocity of the wheel body, world y (its component along the spin axis is the spin, positive rolling forward)" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_state.ang_vel.z" valueReference="122" description="Angular velocity of the wheel body, world z" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="Fx" valueReference="200" description="Soil force on the wheel along wheel x (heading)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="Fy" valueReference="201" description="Soil force on the wheel along wheel y (spin axis, left)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="Fz" valueReference="202" description="Soil force on the wheel along z (up)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="Mx" valueReference="203" description="Soil moment on the wheel about wheel x through the wheel centre (overturning); 0 in bekker_janosi: not modelled" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="My" valueReference="204" description="Soil moment on the wheel about the spin axis through the wheel centre; negative when it resists a driving torque" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="Mz" valueReference="205" description="Soil moment on the wheel about z through the wheel centre (self-aligning); 0 in bekker_janosi: not modelled" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="drawbar_pull" valueReference="206" description="Net traction: soil force along the travel direction" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="side_force" valueReference="207" description="Soil force perpendicular to travel in the ground plane, positive left" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="sinkage" valueReference="208" description="Depth of the wheel&apos;s lowest point below the undisturbed surface" causality="output" variability="continuous">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <ScalarVariable name="slip_ratio" valueReference="209" description="i = 1 - v_travel*cos(beta)/(omega*r)" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="omega_wheel" valueReference="210" description="Spin rate in use: the input, or the free degree of freedom in towed" causality="output" variability="continuous">
      <Real declaredType="AngularVelocity"/>
    </ScalarVariable>
    <ScalarVariable name="v_wheel" valueReference="211" description="Travel speed in use: the input, or the free degree of freedom in self_propelled" causality="output" variability="continuous">
      <Real declaredType="Velocity"/>
    </ScalarVariable>
    <ScalarVariable name="gross_traction" valueReference="212" description="Gross tractive effort -My/r (positive when the soil drives the wheel forward)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="gross_traction_eq16" valueReference="213" description="Gross tractive effort by the paper&apos;s eq. 16 (sum of rim-tangential contact forces times lever arm, over r)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="entry_angle" valueReference="214" description="Angle from the bottom of the wheel, forward, at which the rim enters the soil" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="exit_angle" valueReference="215" description="Angle from the bottom of the wheel, backward, at which the rim leaves the soil" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.force.x" valueReference="230" description="Soil force on the wheel, world x (both interfaces; the world frame is the ground frame)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.force.y" valueReference="231" description="Soil force on the wheel, world y" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.force.z" valueReference="232" description="Soil force on the wheel, world z" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.moment.x" valueReference="233" description="Soil moment on the wheel about the wheel centre, world x" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.moment.y" valueReference="234" description="Soil moment on the wheel about the wheel centre, world y" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_load.moment.z" valueReference="235" description="Soil moment on the wheel about the wheel centre, world z" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="slip_angle_wheel" valueReference="236" description="Side-slip angle in use: the input slip_angle, or derived from wheel_state (heading yaw from the travel direction, positive left)" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="camber" valueReference="237" description="Camber in use: tilt of the spin axis out of the ground plane, positive with the wheel top to the right (0 in kinematics = slip)" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="dem.contacts" valueReference="220" description="Number of wheel-particle contacts (DEM)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="dem.active_particles" valueReference="221" description="Number of particles integrated this step (DEM)" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="dem.kinetic_energy" valueReference="222" description="Kinetic energy of the soil bed (DEM)" causality="output" variability="continuous">
      <Real declaredType="Energy"/>
    </ScalarVariable>
    <ScalarVariable name="dem.max_overlap_ratio" valueReference="223" description="Largest overlap over sphere radius (DEM)" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="dem.wall_per_sim" valueReference="224" description="Wall-clock seconds per simulated second of the last step" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="dem.patch_tiles" valueReference="225" description="Tiles of the moving patch laid and dropped so far (DEM, dem.patch = moving; 0 otherwise): a step that changes it moved the patch" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.pos.x" valueReference="110" description="Wheel 1: alias of wheel_state.pos.x (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.pos.y" valueReference="111" description="Wheel 1: alias of wheel_state.pos.y (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.pos.z" valueReference="112" description="Wheel 1: alias of wheel_state.pos.z (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.rot.e0" valueReference="113" description="Wheel 1: alias of wheel_state.rot.e0 (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.rot.e1" valueReference="114" description="Wheel 1: alias of wheel_state.rot.e1 (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.rot.e2" valueReference="115" description="Wheel 1: alias of wheel_state.rot.e2 (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.rot.e3" valueReference="116" description="Wheel 1: alias of wheel_state.rot.e3 (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.lin_vel.x" valueReference="117" description="Wheel 1: alias of wheel_state.lin_vel.x (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.lin_vel.y" valueReference="118" description="Wheel 1: alias of wheel_state.lin_vel.y (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.lin_vel.z" valueReference="119" description="Wheel 1: alias of wheel_state.lin_vel.z (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.ang_vel.x" valueReference="120" description="Wheel 1: alias of wheel_state.ang_vel.x (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.ang_vel.y" valueReference="121" description="Wheel 1: alias of wheel_state.ang_vel.y (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_state.ang_vel.z" valueReference="122" description="Wheel 1: alias of wheel_state.ang_vel.z (the same value reference)" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.force.x" valueReference="230" description="Wheel 1: alias of wheel_load.force.x (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.force.y" valueReference="231" description="Wheel 1: alias of wheel_load.force.y (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.force.z" valueReference="232" description="Wheel 1: alias of wheel_load.force.z (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.moment.x" valueReference="233" description="Wheel 1: alias of wheel_load.moment.x (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.moment.y" valueReference="234" description="Wheel 1: alias of wheel_load.moment.y (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].wheel_load.moment.z" valueReference="235" description="Wheel 1: alias of wheel_load.moment.z (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].slip_ratio" valueReference="209" description="Wheel 1: alias of slip_ratio (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].slip_angle" valueReference="236" description="Wheel 1: alias of slip_angle_wheel (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].camber" valueReference="237" description="Wheel 1: alias of camber (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[1].sinkage" valueReference="208" description="Wheel 1: alias of sinkage (the same value reference)" causality="output" variability="continuous">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.pos.x" valueReference="300" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.pos.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.pos.y" valueReference="301" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.pos.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.pos.z" valueReference="302" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.pos.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.rot.e0" valueReference="303" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.rot.e0 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.rot.e1" valueReference="304" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.rot.e1 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.rot.e2" valueReference="305" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.rot.e2 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.rot.e3" valueReference="306" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.rot.e3 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.lin_vel.x" valueReference="307" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.lin_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.lin_vel.y" valueReference="308" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.lin_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.lin_vel.z" valueReference="309" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.lin_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.ang_vel.x" valueReference="310" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.ang_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.ang_vel.y" valueReference="311" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.ang_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_state.ang_vel.z" valueReference="312" description="Wheel 2 (used when wheels &gt;= 2): as wheel_state.ang_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.force.x" valueReference="320" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.force.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.force.y" valueReference="321" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.force.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.force.z" valueReference="322" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.force.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.moment.x" valueReference="323" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.moment.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.moment.y" valueReference="324" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.moment.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].wheel_load.moment.z" valueReference="325" description="Wheel 2 (used when wheels &gt;= 2): as wheel_load.moment.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].slip_ratio" valueReference="330" description="Wheel 2 (used when wheels &gt;= 2): as slip_ratio of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].slip_angle" valueReference="331" description="Wheel 2 (used when wheels &gt;= 2): as slip_angle_wheel of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].camber" valueReference="332" description="Wheel 2 (used when wheels &gt;= 2): as camber of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[2].sinkage" valueReference="333" description="Wheel 2 (used when wheels &gt;= 2): as sinkage of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.pos.x" valueReference="400" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.pos.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.pos.y" valueReference="401" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.pos.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.pos.z" valueReference="402" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.pos.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.rot.e0" valueReference="403" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.rot.e0 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.rot.e1" valueReference="404" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.rot.e1 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.rot.e2" valueReference="405" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.rot.e2 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.rot.e3" valueReference="406" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.rot.e3 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.lin_vel.x" valueReference="407" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.lin_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.lin_vel.y" valueReference="408" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.lin_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.lin_vel.z" valueReference="409" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.lin_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.ang_vel.x" valueReference="410" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.ang_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.ang_vel.y" valueReference="411" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.ang_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_state.ang_vel.z" valueReference="412" description="Wheel 3 (used when wheels &gt;= 3): as wheel_state.ang_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.force.x" valueReference="420" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.force.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.force.y" valueReference="421" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.force.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.force.z" valueReference="422" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.force.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.moment.x" valueReference="423" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.moment.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.moment.y" valueReference="424" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.moment.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].wheel_load.moment.z" valueReference="425" description="Wheel 3 (used when wheels &gt;= 3): as wheel_load.moment.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].slip_ratio" valueReference="430" description="Wheel 3 (used when wheels &gt;= 3): as slip_ratio of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].slip_angle" valueReference="431" description="Wheel 3 (used when wheels &gt;= 3): as slip_angle_wheel of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].camber" valueReference="432" description="Wheel 3 (used when wheels &gt;= 3): as camber of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[3].sinkage" valueReference="433" description="Wheel 3 (used when wheels &gt;= 3): as sinkage of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Length"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.pos.x" valueReference="500" description="Wheel 4 (used when wheels = 4): as wheel_state.pos.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.pos.y" valueReference="501" description="Wheel 4 (used when wheels = 4): as wheel_state.pos.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.pos.z" valueReference="502" description="Wheel 4 (used when wheels = 4): as wheel_state.pos.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Length" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.rot.e0" valueReference="503" description="Wheel 4 (used when wheels = 4): as wheel_state.rot.e0 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.rot.e1" valueReference="504" description="Wheel 4 (used when wheels = 4): as wheel_state.rot.e1 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.rot.e2" valueReference="505" description="Wheel 4 (used when wheels = 4): as wheel_state.rot.e2 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.rot.e3" valueReference="506" description="Wheel 4 (used when wheels = 4): as wheel_state.rot.e3 of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Dimensionless" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.lin_vel.x" valueReference="507" description="Wheel 4 (used when wheels = 4): as wheel_state.lin_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.07651840000000001"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.lin_vel.y" valueReference="508" description="Wheel 4 (used when wheels = 4): as wheel_state.lin_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.lin_vel.z" valueReference="509" description="Wheel 4 (used when wheels = 4): as wheel_state.lin_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="Velocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.ang_vel.x" valueReference="510" description="Wheel 4 (used when wheels = 4): as wheel_state.ang_vel.x of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.ang_vel.y" valueReference="511" description="Wheel 4 (used when wheels = 4): as wheel_state.ang_vel.y of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.36492802392970647"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_state.ang_vel.z" valueReference="512" description="Wheel 4 (used when wheels = 4): as wheel_state.ang_vel.z of wheel 1" causality="input" variability="continuous">
      <Real declaredType="AngularVelocity" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.force.x" valueReference="520" description="Wheel 4 (used when wheels = 4): as wheel_load.force.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.force.y" valueReference="521" description="Wheel 4 (used when wheels = 4): as wheel_load.force.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.force.z" valueReference="522" description="Wheel 4 (used when wheels = 4): as wheel_load.force.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Force"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.moment.x" valueReference="523" description="Wheel 4 (used when wheels = 4): as wheel_load.moment.x of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.moment.y" valueReference="524" description="Wheel 4 (used when wheels = 4): as wheel_load.moment.y of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].wheel_load.moment.z" valueReference="525" description="Wheel 4 (used when wheels = 4): as wheel_load.moment.z of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Torque"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].slip_ratio" valueReference="530" description="Wheel 4 (used when wheels = 4): as slip_ratio of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Dimensionless"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].slip_angle" valueReference="531" description="Wheel 4 (used when wheels = 4): as slip_angle_wheel of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].camber" valueReference="532" description="Wheel 4 (used when wheels = 4): as camber of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Angle"/>
    </ScalarVariable>
    <ScalarVariable name="wheel[4].sinkage" valueReference="533" description="Wheel 4 (used when wheels = 4): as sinkage of wheel 1" causality="output" variability="continuous">
      <Real declaredType="Length"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
