<?xml version="1.0" encoding="UTF-8"?>
<!-- Edge "UV" runs from node U to node V; every street is two-way (lane counts come from the types).
     Crescent (K1-C-K3) and Lakeview Drive (J3-L) are circular arcs (radius 250 m). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="WJ1" from="W" to="J1" type="main" name="Main Street"/>
    <edge id="J1W" from="J1" to="W" type="main" name="Main Street"/>
    <edge id="J1J2" from="J1" to="J2" type="main" name="Main Street"/>
    <edge id="J2J1" from="J2" to="J1" type="main" name="Main Street"/>
    <edge id="J2J3" from="J2" to="J3" type="main" name="Main Street"/>
    <edge id="J3J2" from="J3" to="J2" type="main" name="Main Street"/>
    <edge id="J3E" from="J3" to="E" type="main" name="Main Street"/>
    <edge id="EJ3" from="E" to="J3" type="main" name="Main Street"/>
    <edge id="J1K1" from="J1" to="K1" type="local" name="Oak Street"/>
    <edge id="K1J1" from="K1" to="J1" type="local" name="Oak Street"/>
    <edge id="J2K2" from="J2" to="K2" type="collector" name="Elm Street"/>
    <edge id="K2J2" from="K2" to="J2" type="collector" name="Elm Street"/>
    <edge id="K2C" from="K2" to="C" type="collector" name="Elm Street"/>
    <edge id="CK2" from="C" to="K2" type="collector" name="Elm Street"/>
    <edge id="CN" from="C" to="N" type="collector" name="Elm Street"/>
    <edge id="NC" from="N" to="C" type="collector" name="Elm Street"/>
    <edge id="J2L" from="J2" to="L" type="collector" name="Elm Street"/>
    <edge id="LJ2" from="L" to="J2" type="collector" name="Elm Street"/>
    <edge id="LS" from="L" to="S" type="collector" name="Elm Street"/>
    <edge id="SL" from="S" to="L" type="collector" name="Elm Street"/>
    <edge id="J3K3" from="J3" to="K3" type="collector" name="Pine Street"/>
    <edge id="K3J3" from="K3" to="J3" type="collector" name="Pine Street"/>
    <edge id="K1K2" from="K1" to="K2" type="local" name="Birch Street"/>
    <edge id="K2K1" from="K2" to="K1" type="local" name="Birch Street"/>
    <edge id="K2K3" from="K2" to="K3" type="local" name="Birch Street"/>
    <edge id="K3K2" from="K3" to="K2" type="local" name="Birch Street"/>
    <edge id="K1C" from="K1" to="C" type="collector" name="Crescent" shape="-250,200 -247.86,232.63 -241.48,264.7 -230.97,295.67 -216.51,325 -198.34,352.19 -176.78,376.78 -152.19,398.34 -125,416.51 -95.67,430.97 -64.7,441.48 -32.63,447.86 0,450"/>
    <edge id="CK1" from="C" to="K1" type="collector" name="Crescent" shape="0,450 -32.63,447.86 -64.7,441.48 -95.67,430.97 -125,416.51 -152.19,398.34 -176.78,376.78 -198.34,352.19 -216.51,325 -230.97,295.67 -241.48,264.7 -247.86,232.63 -250,200"/>
    <edge id="CK3" from="C" to="K3" type="collector" name="Crescent" shape="0,450 32.63,447.86 64.7,441.48 95.67,430.97 125,416.51 152.19,398.34 176.78,376.78 198.34,352.19 216.51,325 230.97,295.67 241.48,264.7 247.86,232.63 250,200"/>
    <edge id="K3C" from="K3" to="C" type="collector" name="Crescent" shape="250,200 247.86,232.63 241.48,264.7 230.97,295.67 216.51,325 198.34,352.19 176.78,376.78 152.19,398.34 125,416.51 95.67,430.97 64.7,441.48 32.63,447.86 0,450"/>
    <edge id="J3L" from="J3" to="L" type="local" name="Lakeview Drive" shape="250,0 247.86,-32.63 241.48,-64.7 230.97,-95.67 216.51,-125 198.34,-152.19 176.78,-176.78 152.19,-198.34 125,-216.51 95.67,-230.97 64.7,-241.48 32.63,-247.86 0,-250"/>
    <edge id="LJ3" from="L" to="J3" type="local" name="Lakeview Drive" shape="0,-250 32.63,-247.86 64.7,-241.48 95.67,-230.97 125,-216.51 152.19,-198.34 176.78,-176.78 198.34,-152.19 216.51,-125 230.97,-95.67 241.48,-64.7 247.86,-32.63 250,0"/>
</edges>
