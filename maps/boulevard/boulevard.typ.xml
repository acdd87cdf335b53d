<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <type id="boulevard" numLanes="3" speed="13.89" priority="4" width="3.4" sidewalkWidth="2.5"/>
    <type id="street"    numLanes="1" speed="11.11" priority="1" width="3.3" sidewalkWidth="2.0"/>
</types>
