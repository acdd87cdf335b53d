<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <type id="arterial" numLanes="3" speed="16.67" priority="4" width="3.25" sidewalkWidth="2.5"/>
    <type id="local"    numLanes="1" speed="13.89" priority="2" width="3.5"  sidewalkWidth="2.0"/>
    <type id="ring"     numLanes="1" speed="8.33"  priority="3" width="4.5"  sidewalkWidth="2.0"/>
</types>
