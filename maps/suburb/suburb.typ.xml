<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <!-- 40 km/h everywhere, 2 m sidewalks. Main Street has 2 lanes per direction, all other streets 1.
         The edge priority decides right of way at "priority" and "priority_stop" nodes. -->
    <type id="main"      numLanes="2" speed="11.11" priority="3" width="3.5" sidewalkWidth="2.0"/>
    <type id="collector" numLanes="1" speed="11.11" priority="2" width="3.25" sidewalkWidth="2.0"/>
    <type id="local"     numLanes="1" speed="11.11" priority="1" width="3.0" sidewalkWidth="2.0"/>
</types>
