<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <type id="motorway" numLanes="3" speed="33.33" priority="10" width="3.75" disallow="pedestrian bicycle moped"/>
    <type id="ramp"     numLanes="1" speed="22.22" priority="5"  width="3.75" disallow="pedestrian bicycle moped" spreadType="center"/>
    <type id="local"    numLanes="1" speed="13.89" priority="7"  width="3.5"  sidewalkWidth="2.0"/>
</types>
