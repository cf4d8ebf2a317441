<?xml version="1.0" encoding="UTF-8"?>
<OspModelDescription xmlns="https://open-simulation-platform.com/OspModelDescription/1.0.0" version="1.0">
  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <VariableGroups>
    <Force name="separation_force">
      <Variable ref="f_sep"/>
    </Force>
    <Force name="external_force">
      <Variable ref="f_ext"/>
    </Force>
  </VariableGroups>
</OspModelDescription>
