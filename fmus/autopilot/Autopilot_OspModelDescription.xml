<?xml version="1.0" encoding="UTF-8"?>
<OspModelDescription xmlns="https://open-simulation-platform.com/OspModelDescription/1.0.0" version="1.0">
  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
  </UnitDefinitions>
  <VariableGroups>
    <Torque name="elevator_moment">
      <Variable ref="M_elev"/>
    </Torque>
    <Force name="separation_force">
      <Variable ref="f_sep"/>
    </Force>
    <LinearVelocity name="uuv_velocity">
      <Variable ref="vx_u"/>
      <Variable ref="vy_u"/>
    </LinearVelocity>
  </VariableGroups>
</OspModelDescription>
